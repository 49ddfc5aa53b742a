#include "guard.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include "energy.h"
#include "vec3.h"

/* The first particle (lowest index, so the report does not depend on the
 * threads) whose state is not finite or that has left the drum. */
static int64_t first_bad_particle(const tb_sim *s)
{
    double R = 0.5 * s->scene.diameter, L = s->scene.length;
    int64_t bad = s->n;
#pragma omp parallel for schedule(static) if (s->n > TB_PARALLEL_MIN) reduction(min : bad)
    for (int64_t p = 0; p < s->n; p++)
        if (tb_guard_particle_bad(s, p, R, L) && p < bad) bad = p;
    return bad;
}

/* The particle with the most kinetic (translation + rotation) energy: where
 * an unstable mode shows first. */
static int64_t most_energetic(const tb_sim *s, double *energy)
{
    int64_t best = 0;
    *energy = -1.0;
    for (int64_t p = 0; p < s->n; p++) {
        double e = 0.5 * s->mass[p] * v3_dot(s->vel[p], s->vel[p]) +
                   0.5 / s->inv_inertia[p] * v3_dot(s->omega[p], s->omega[p]);
        if (e > *energy) { *energy = e; best = p; }
    }
    return best;
}

/* The window residual, checked once per TB_GUARD_ENERGY_EVERY steps: the
 * energy sum costs about one pass over the pairs without forces, well under
 * 1% of the steps between two checks. Summing it every step would cost as
 * much again as a force pass for no gain: a blow-up fast enough to go from
 * bounded to non-finite within 100 steps is caught by the overlap and
 * finiteness checks of every step, and what the residual is for, an energy
 * gain that leaves overlaps moderate (an unstable transverse mode, held in
 * check by the caps and resets, pumps energy in for hundreds of steps), is
 * a sustained one. */
_Static_assert(TB_GUARD_WINDOW <= (int)(sizeof ((tb_sim *)0)->guard_ref / sizeof ((tb_sim *)0)->guard_ref[0]),
               "the window must fit tb_sim's guard_ref");

static int check_energy(tb_sim *s, tb_error *err)
{
    if (s->step % TB_GUARD_ENERGY_EVERY != 0 || s->n == 0) return TB_OK;
    tb_energy e = tb_energy_compute(s);
    struct tb_guard_ref now = {s->step, tb_energy_total(e), s->work_wall, s->work_growth,
                               s->dissipated};
    int rc = TB_OK;
    if (s->guard_nref > 0) {
        /* the oldest check of the window */
        int64_t oldest = s->guard_nref < TB_GUARD_WINDOW ? 0 : s->guard_nref % TB_GUARD_WINDOW;
        const struct tb_guard_ref *r = &s->guard_ref[oldest];
        double scale = tb_energy_scale(s);
        double residual = tb_energy_residual(now.energy - r->energy, now.work_wall - r->work_wall,
                                             now.work_growth - r->work_growth,
                                             now.dissipated - r->dissipated, scale);
        if (!(fabs(residual) <= TB_GUARD_RESIDUAL)) {
            double ek;
            int64_t p = most_energetic(s, &ek);
            rc = tb_fail(err, TB_EBLOWUP, "numerical blow-up at step %lld: energy residual %.3g "
                         "over steps %lld..%lld (limit %.2g of N m g D = %.6g); particle id %d "
                         "has the most kinetic energy (%.6g)", (long long)s->step, residual,
                         (long long)r->step, (long long)s->step, TB_GUARD_RESIDUAL, scale,
                         s->id[p], ek);
        }
    }
    s->guard_ref[s->guard_nref % TB_GUARD_WINDOW] = now;
    s->guard_nref++;
    return rc;
}

int tb_guard_check(tb_sim *s, double step_overlap, tb_error *err)
{
    return tb_guard_check_found(s, first_bad_particle(s), step_overlap, err);
}

int tb_guard_check_found(tb_sim *s, int64_t bad, double step_overlap, tb_error *err)
{
    if (bad < s->n) {
        tb_vec3 r = s->pos[bad];
        const char *what = isfinite(r.x * r.x + r.y * r.y + r.z) ? "position outside the drum"
                                                                : "non-finite position/velocity/spin";
        return tb_fail(err, TB_EBLOWUP, "numerical blow-up at step %lld: particle id %d: %s "
                       "(x %.6g %.6g %.6g)", (long long)s->step, s->id[bad], what, r.x, r.y, r.z);
    }
    if (step_overlap > TB_BLOWUP_OVERLAP) {
        int64_t worst = s->step_overlap_at;
        return tb_fail(err, TB_EBLOWUP, "numerical blow-up at step %lld: overlap %.3g of the "
                       "diameter at particle id %d (limit %.2g)", (long long)s->step,
                       step_overlap, s->id[worst], TB_BLOWUP_OVERLAP);
    }
    return check_energy(s, err);
}
