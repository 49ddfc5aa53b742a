/* The energy terms of the balance: kinetic (translation, rotation),
 * potential (m g y) and elastic (normal springs 1/2 k_n delta^2 and
 * transverse springs 1/2 k_g |u|^2, pairs and boundaries). Needs a current
 * neighbour list. */
#ifndef TB_ENERGY_H
#define TB_ENERGY_H

#include "sim.h"

tb_energy tb_energy_compute(const tb_sim *s);

/* Scale of the residual: N m_mean g D (not zero for a bed at rest). */
double tb_energy_scale(const tb_sim *s);

/* The balance's total energy E = kinetic + rotational + potential + elastic. */
double tb_energy_total(tb_energy e);

/* The balance over an interval, the one formula of the closing line, the
 * runtime guard and the per-revolution series: (dE - W_wall - W_growth + D)
 * / scale, from the interval's changes of E and of the accumulators (D: the
 * contacts' dissipation, contact.h). */
double tb_energy_residual(double d_energy, double d_work_wall, double d_work_growth,
                          double d_dissipated, double scale);

#endif
