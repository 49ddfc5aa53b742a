/* Allocation of the state, and the clock: steps, time and revolutions. */
#include "sim.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pairlist.h"

static void *zalloc(size_t count, size_t size, int *ok)
{
    void *p = calloc(count ? count : 1, size);
    if (!p) *ok = 0;
    return p;
}

int tb_sim_create(tb_sim *s, const tb_scene *sc, int64_t n, tb_error *err)
{
    memset(s, 0, sizeof *s);
    s->scene = *sc;
    s->n = n;
    s->dt = sc->dt;
    s->grow_scale0 = 1.0;
    s->grow_steps = 0;

    double gmax = 0.0, mumax = 0.0;
    for (int a = 0; a < sc->nspecies; a++)
        for (int b = 0; b < sc->nspecies; b++) {
            if (sc->gamma_s_pair[a][b] > gmax) gmax = sc->gamma_s_pair[a][b];
            if (sc->mu_pair[a][b] > mumax) mumax = sc->mu_pair[a][b];
        }
    /* Eq. 2 is capped by mu |f_n|: with mu = 0 everywhere it vanishes, and
     * without k_g there is nothing to integrate. */
    s->has_transverse = mumax > 0.0 && (gmax > 0.0 || sc->kg > 0.0);
    s->has_history = mumax > 0.0 && sc->kg > 0.0;

    int ok = 1;
    size_t N = (size_t)n;
    s->id = zalloc(N, sizeof *s->id, &ok);
    s->species = zalloc(N, sizeof *s->species, &ok);
    s->diameter = zalloc(N, sizeof(double), &ok);
    s->dcontact = zalloc(N, sizeof(double), &ok);
    s->mass = zalloc(N, sizeof(double), &ok);
    s->inv_mass = zalloc(N, sizeof(double), &ok);
    s->inv_inertia = zalloc(N, sizeof(double), &ok);
    s->pos = zalloc(N, sizeof(tb_vec3), &ok);
    s->vel = zalloc(N, sizeof(tb_vec3), &ok);
    s->omega = zalloc(N, sizeof(tb_vec3), &ok);
    s->force = zalloc(N, sizeof(tb_vec3), &ok);
    s->torque = zalloc(N, sizeof(tb_vec3), &ok);
    s->pos_at_build = zalloc(N, sizeof(tb_vec3), &ok);
    if (s->has_history && sc->wall_rough) s->wall_u = zalloc(N, sizeof(tb_vec3), &ok);
    if (s->has_history && sc->end_plates_rough) {
        s->plate_u[0] = zalloc(N, sizeof(tb_vec3), &ok);
        s->plate_u[1] = zalloc(N, sizeof(tb_vec3), &ok);
    }
    if (!ok) {
        tb_sim_free(s);
        return tb_fail(err, TB_ENOMEM, "out of memory allocating %lld particles", (long long)n);
    }
    return TB_OK;
}

/* Fills mass, inverse mass and inverse inertia from the diameters:
 * m = d^3 (density 6/pi), I = m d^2 / 10 (solid sphere). */
void tb_sim_set_masses(tb_sim *s)
{
    s->dmax = 0.0;
    for (int64_t p = 0; p < s->n; p++) {
        double d = s->diameter[p];
        double m = d * d * d;
        s->mass[p] = m;
        s->inv_mass[p] = 1.0 / m;
        s->inv_inertia[p] = 10.0 / (m * d * d);
        if (d > s->dmax) s->dmax = d;
    }
}

void tb_sim_free(tb_sim *s)
{
    free(s->id); free(s->species); free(s->diameter); free(s->dcontact);
    free(s->mass); free(s->inv_mass); free(s->inv_inertia);
    free(s->pos); free(s->vel); free(s->omega); free(s->force); free(s->torque);
    free(s->vel_damp); free(s->omega_damp);
    free(s->pos_at_build); free(s->wall_u); free(s->plate_u[0]); free(s->plate_u[1]);
    for (int g = 0; g < 2; g++) {
        free(s->grid[g].start); free(s->grid[g].items); free(s->grid[g].xyzd);
    }
    free(s->pair_count);
    free(s->nb_scratch); free(s->nb_qpos); free(s->nb_found); free(s->nb_fill);
    free(s->pair_sum); free(s->block_sums); free(s->p_diss); free(s->p_work);
    free(s->segments);
    tb_pairlist_free(&s->pairs);
    tb_pairlist_free(&s->pairs_prev);
    memset(s, 0, sizeof *s);
}

int64_t tb_sim_rev_end_step(const tb_sim *s, int64_t k)
{
    if (k <= 0) return 0;
    double period = 2.0 * M_PI / s->scene.omega;
    double end = ceil((double)k * period / s->dt);
    /* range-checked before the cast: beyond int64 (or NaN) is never reached */
    if (!(end < 0x1p63)) return INT64_MAX;
    return (int64_t)end;
}

int64_t tb_sim_revs_done_at(const tb_sim *s, int64_t step)
{
    if (!(s->scene.omega > 0.0)) return 0;
    /* the largest k with rev_end_step(k) <= step, by bisection: the end step
     * is non-decreasing in k, so this is exact, and it takes at most 63
     * probes whatever the clock holds (an estimate corrected one revolution
     * at a time ran unboundedly when the end step overflowed) */
    int64_t lo = 0, hi = INT64_MAX;   /* end(lo) <= step < end(hi), unless ... */
    if (tb_sim_rev_end_step(s, hi) <= step) return hi;   /* ... no end is beyond it */
    while (hi - lo > 1) {
        int64_t mid = lo + (hi - lo) / 2;
        if (tb_sim_rev_end_step(s, mid) <= step) lo = mid;
        else hi = mid;
    }
    return lo;
}

int64_t tb_sim_revs_done(const tb_sim *s) { return tb_sim_revs_done_at(s, s->step); }

int tb_sim_check_clock(const tb_sim *s, tb_error *err)
{
    const tb_scene *sc = &s->scene;
    if (!(isfinite(s->dt) && s->dt > 0.0))
        return tb_fail(err, TB_EINVAL, "%s: dt %g: not a finite number > 0", sc->path, s->dt);
    if (s->step < 0 || s->step > TB_STEP_MAX || s->grow_steps < 0 || s->grow_steps > TB_STEP_MAX)
        return tb_fail(err, TB_EINVAL, "%s: step %lld, settling to step %lld: beyond the largest "
                       "step %lld (2^53)", sc->path, (long long)s->step, (long long)s->grow_steps,
                       (long long)TB_STEP_MAX);
    if (sc->omega > 0.0) {
        double per_rev = 2.0 * M_PI / sc->omega / s->dt;
        if (!(per_rev >= 1.0 && per_rev <= (double)TB_STEP_MAX))
            return tb_fail(err, TB_EINVAL, "%s: [drum] omega %.10g with dt %.10g: a revolution of "
                           "%.6g steps, outside 1 .. %lld (2^53)", sc->path, sc->omega, s->dt,
                           per_rev, (long long)TB_STEP_MAX);
    }
    return TB_OK;
}

static const char *const target_option[] = {"--to-rev", "--revs", "--to-step", "--steps"};

int tb_sim_target_step(const tb_sim *s, int mode, int64_t value, int64_t *target, tb_error *err)
{
    const char *opt = mode >= TB_TARGET_TO_REV && mode <= TB_TARGET_STEPS ? target_option[mode] : "?";
    *target = s->step;
    if (value < 0) return tb_fail(err, TB_EINVAL, "%s %lld: must be >= 0", opt, (long long)value);
    int64_t end;
    switch (mode) {
    case TB_TARGET_TO_REV:
    case TB_TARGET_REVS: {
        if (!(s->scene.omega > 0.0))
            return tb_fail(err, TB_EINVAL, "%s: [drum] omega is 0: revolutions are undefined; use "
                           "--to-step or --steps", opt);
        int64_t k = value;
        if (mode == TB_TARGET_REVS) {
            int64_t done = tb_sim_revs_done(s);
            if (value > INT64_MAX - done)
                return tb_fail(err, TB_EINVAL, "%s %lld: revolution %lld + %lld is beyond int64",
                               opt, (long long)value, (long long)done, (long long)value);
            k = done + value;
        }
        end = tb_sim_rev_end_step(s, k);
        if (end > TB_STEP_MAX)
            return tb_fail(err, TB_EINVAL, "%s %lld: revolution %lld ends at step %.6g (%.6g "
                           "steps a revolution), beyond the largest step %lld (2^53)",
                           opt, (long long)value, (long long)k,
                           ceil((double)k * (2.0 * M_PI / s->scene.omega) / s->dt),
                           2.0 * M_PI / s->scene.omega / s->dt, (long long)TB_STEP_MAX);
        break;
    }
    case TB_TARGET_TO_STEP:
        end = value;
        if (end > TB_STEP_MAX)
            return tb_fail(err, TB_EINVAL, "%s %lld: beyond the largest step %lld (2^53)", opt,
                           (long long)value, (long long)TB_STEP_MAX);
        break;
    case TB_TARGET_STEPS:
        if (s->step > TB_STEP_MAX || value > TB_STEP_MAX - s->step)
            return tb_fail(err, TB_EINVAL, "%s %lld: from step %lld the run would end beyond the "
                           "largest step %lld (2^53)", opt, (long long)value, (long long)s->step,
                           (long long)TB_STEP_MAX);
        end = s->step + value;
        break;
    default:
        return tb_fail(err, TB_EINVAL, "unknown advance request %d", mode);
    }
    *target = end;
    return TB_OK;
}

double tb_sim_time(const tb_sim *s)
{
    return (double)s->step * s->dt;
}
