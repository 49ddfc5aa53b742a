/* Runtime guards: after every step, the checks that call a state a
 * numerical blow-up (docs/faults.md). A trip returns TB_EBLOWUP with the
 * step, the particle and the quantity; the caller never writes that state.
 * The guards only read the state: they change no bit of a trajectory. */
#ifndef TB_GUARD_H
#define TB_GUARD_H

#include "sim.h"

#include "guard_limits.h"  /* TB_BLOWUP_OVERLAP, TB_GUARD_RESIDUAL (shared with the analysis) */

/* The checks after a step: every particle finite and inside the drum, the
 * step's largest overlap (computed by the force pass) within
 * TB_BLOWUP_OVERLAP, and at the end of each energy window its residual. */
int tb_guard_check(tb_sim *s, double step_overlap, tb_error *err);

#endif
