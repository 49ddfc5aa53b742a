/* Runtime guards: after every step, the checks that call a state a
 * numerical blow-up (docs/faults.md). A trip returns TB_EBLOWUP with the
 * step, the particle and the quantity; the caller never writes that state.
 * The guards only read the state: they change no bit of a trajectory. */
#ifndef TB_GUARD_H
#define TB_GUARD_H

#include <math.h>

#include "sim.h"

#include "guard_limits.h"  /* TB_BLOWUP_OVERLAP, TB_GUARD_RESIDUAL (shared with the analysis) */

/* Whether p's state is not finite or p has left the drum (a diameter past
 * the curved wall or an end plate); R, L: the drum's radius and length. */
static inline int tb_guard_particle_bad(const tb_sim *s, int64_t p, double R, double L)
{
    tb_vec3 r = s->pos[p], v = s->vel[p], w = s->omega[p];
    double sum = r.x + r.y + r.z + v.x + v.y + v.z + w.x + w.y + w.z;
    double rho2 = r.x * r.x + r.y * r.y;
    double a = s->diameter[p];
    return !isfinite(sum) || rho2 > (R + a) * (R + a) || r.z < -a || r.z > L + a;
}

/* The checks after a step: every particle finite and inside the drum, the
 * step's largest overlap (computed by the force pass) within
 * TB_BLOWUP_OVERLAP, and at the end of each energy window its residual. */
int tb_guard_check(tb_sim *s, double step_overlap, tb_error *err);

/* The same, for a caller that has looked for the first bad particle
 * itself (the lowest index with tb_guard_particle_bad, s->n for none) in a
 * pass of its own: Verlet's closing kick. */
int tb_guard_check_found(tb_sim *s, int64_t bad, double step_overlap, tb_error *err);

#endif
