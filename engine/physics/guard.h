/* Runtime guards: after every step, the checks that call a state a
 * numerical blow-up (docs/faults.md). A trip returns TB_EBLOWUP with the
 * step, the particle and the quantity; the caller never writes that state.
 * The guards only read the state: they change no bit of a trajectory. */
#ifndef TB_GUARD_H
#define TB_GUARD_H

#include "sim.h"

/* Largest overlap (fraction of d_ij) the engine accepts before it calls the
 * state a numerical blow-up: beyond it two centres nearly coincide and the
 * contact normal loses its meaning. The model's soft k_n legitimately gives
 * large overlaps where a collapsing lattice hits the wall (run C's start
 * reaches about 0.6 there), so the guard sits well above those. */
#define TB_BLOWUP_OVERLAP 0.9

/* The energy residual (dE - W_wall - W_growth + D) / (N m g D) is checked
 * every TB_GUARD_ENERGY_EVERY steps (at multiples of it) over the window of
 * the last TB_GUARD_WINDOW checks (1000 steps; shorter at the start of an
 * invocation) and may not exceed TB_GUARD_RESIDUAL in magnitude: energy
 * enough to lift every particle by a drum diameter, made from nothing within
 * 1000 steps. Stable runs at dt = auto stay 2.3 times below it at worst (the
 * stress matrix's centrifuge, 0.43, a first-order error that halves with
 * dt); a dt beyond the stability bound trips it within a few hundred steps
 * (docs/faults.md, docs/accuracy-stress.md). */
#define TB_GUARD_ENERGY_EVERY 100
#define TB_GUARD_WINDOW 10
#define TB_GUARD_RESIDUAL 1.0

/* The checks after a step: every particle finite and inside the drum, the
 * step's largest overlap (computed by the force pass) within
 * TB_BLOWUP_OVERLAP, and at the end of each energy window its residual. */
int tb_guard_check(tb_sim *s, double step_overlap, tb_error *err);

#endif
