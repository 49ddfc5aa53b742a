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

#endif
