#include "verlet.h"

#include <math.h>
#include <stdlib.h>

#include "energy.h"
#include "forces.h"
#include "guard.h"
#include "neighbor.h"
#include "pair_contact.h"

/* [choice] skin 0.4 for Verlet (about a third of a small diameter):
 * rebuilds every ~20 steps at the paper's speeds. The trajectory does not
 * depend on it (the list holds every touching pair for any skin: same
 * bits); since the force pass got cheaper the build weighs more, and run
 * A is 3-4 % faster at 0.35-0.5 than at 0.3 (docs/performance.md).
 * ARKODE keeps 0.3: its rebuilds and the refusal of an interval that
 * moves a particle more than skin/4 (0.075, docs/scene.md) are its
 * contract. -DTB_SKIN=... for the measurement. */
#ifndef TB_SKIN
#define TB_SKIN 0.4
#endif
#define TB_ARKODE_SKIN 0.3

double tb_growth_scale(const tb_sim *s, int64_t step)
{
    if (s->grow_steps <= 0 || step >= s->grow_steps) return 1.0;
    return s->grow_scale0 + (1.0 - s->grow_scale0) * ((double)step / (double)s->grow_steps);
}

static void set_contact_diameters(tb_sim *s)
{
    double g = tb_growth_scale(s, s->step);
#pragma omp parallel for schedule(static) if (s->n > TB_PARALLEL_MIN)
    for (int64_t p = 0; p < s->n; p++)
        s->dcontact[p] = g == 1.0 ? s->diameter[p] : s->diameter[p] * g;
}

int tb_verlet_prepare(tb_sim *s, tb_error *err)
{
    /* a clock beyond range would make the revolution arithmetic (here and in
     * the output's schedule) overflow: refused before any of it runs */
    int rc = tb_sim_check_clock(s, err);
    if (rc) return rc;
    size_t n = (size_t)s->n + 1;
    free(s->pair_sum); free(s->block_sums); free(s->p_diss); free(s->p_work);
    s->pair_sum = NULL;
    s->block_sums = NULL;
    s->p_diss = s->p_work = NULL;
    free(s->vel_damp); free(s->omega_damp);
    s->vel_damp = s->omega_damp = NULL;
    if (s->scene.damping_predicted) {
        s->vel_damp = calloc(n, sizeof(tb_vec3));
        s->omega_damp = calloc(n, sizeof(tb_vec3));
        if (!s->vel_damp || !s->omega_damp)
            return tb_fail(err, TB_ENOMEM, "out of memory for %lld particles", (long long)s->n);
    }
    /* one cache line per particle's sums (a read-modify-write per pair) */
    void *sums = NULL;
    if (posix_memalign(&sums, 64, n * sizeof *s->pair_sum) != 0)
        return tb_fail(err, TB_ENOMEM, "out of memory for %lld particles", (long long)s->n);
    s->pair_sum = sums;
    for (size_t p = 0; p < n; p++) s->pair_sum[p] = tb_pair_sum_zero;
    s->block_sums = calloc(2 * (size_t)tb_det_blocks(s->n) + 2, sizeof(double));
    s->p_diss = calloc(n, sizeof(double));
    s->p_work = calloc(n, sizeof(double));
    if (!s->block_sums || !s->p_diss || !s->p_work)
        return tb_fail(err, TB_ENOMEM, "out of memory for %lld particles", (long long)s->n);
    set_contact_diameters(s);
    rc = tb_neighbor_init(s, s->scene.integrator == TB_INTEGRATOR_ARKODE ? TB_ARKODE_SKIN : TB_SKIN, err);
    if (rc) return rc;
    return tb_neighbor_build(s, err);
}

/* At step 0 the velocities are full-step ones already: the damping sees
 * them as they are. */
void tb_verlet_initial_forces(tb_sim *s)
{
    if (s->vel_damp)
        for (int64_t p = 0; p < s->n; p++) {
            s->vel_damp[p] = s->vel[p];
            s->omega_damp[p] = s->omega[p];
        }
    tb_forces_compute(s);
}

/* A half kick of p: v += dt/2 F/m, omega += dt/2 tau/I (hm, hi: dt/2 over
 * the mass and the moment of inertia). */
static inline void half_kick(tb_sim *s, int64_t p, double hm, double hi)
{
    s->vel[p].x += hm * s->force[p].x;
    s->vel[p].y += hm * s->force[p].y;
    s->vel[p].z += hm * s->force[p].z;
    s->omega[p].x += hi * s->torque[p].x;
    s->omega[p].y += hi * s->torque[p].y;
    s->omega[p].z += hi * s->torque[p].z;
}

/* The particle passes of a step, each fused into one loop over the
 * particles so that the arrays are streamed once and the threads meet once
 * (every particle's arithmetic is what it was as separate loops, in the
 * same order: the same bits).
 *
 * Opening: the half kick v(n+1/2) = v(n) + dt/2 F(n)/m (and the spin),
 * the drift, the displacement since the last list build (returned, its
 * largest square), and with [run] damping_velocity = predicted the
 * damping's velocities v(n+1) ~ v(n+1/2) + dt/2 F(n)/m from the last
 * forces, second order in dt where the half-step velocity is first (they
 * do not depend on the positions, so the list build between does not
 * change them). */
static double open_step(tb_sim *s)
{
    double h = 0.5 * s->dt, dt = s->dt, m = 0.0;
    int predict = s->vel_damp != NULL;
#pragma omp parallel for schedule(static) reduction(max : m) if (s->n > TB_PARALLEL_MIN)
    for (int64_t p = 0; p < s->n; p++) {
        double hm = h * s->inv_mass[p], hi = h * s->inv_inertia[p];
        half_kick(s, p, hm, hi);
        s->pos[p].x += dt * s->vel[p].x;
        s->pos[p].y += dt * s->vel[p].y;
        s->pos[p].z += dt * s->vel[p].z;
        double d2 = tb_neighbor_disp2(s, p);
        if (d2 > m) m = d2;
        if (predict) {
            s->vel_damp[p] = v3_add(s->vel[p], v3_scale(s->force[p], hm));
            s->omega_damp[p] = v3_add(s->omega[p], v3_scale(s->torque[p], hi));
        }
    }
    return m;
}

/* Closing, on each chunk of the force pass's shares as soon as its forces
 * are final: the half kick to v(n+1) with the new forces, and the guard's
 * look for the first particle not finite or out of the drum (per share,
 * the lowest; n for none). */
typedef struct closing {
    int64_t bad[TB_MAX_SHARES];
} closing;

static void close_chunk(tb_sim *s, int t, int64_t p0, int64_t p1, void *ctx)
{
    closing *c = ctx;
    double h = 0.5 * s->dt, R = 0.5 * s->scene.diameter, L = s->scene.length;
    int64_t bad = c->bad[t];
    for (int64_t p = p0; p < p1; p++) {
        double hm = h * s->inv_mass[p], hi = h * s->inv_inertia[p];
        half_kick(s, p, hm, hi);
        if (tb_guard_particle_bad(s, p, R, L) && p < bad) bad = p;
    }
    c->bad[t] = bad;
}

/* The settling growth: new contact diameters at this step, and the elastic
 * energy that growing them put into the contacts (a work term of the
 * balance, exact rather than integrated). */
static void grow(tb_sim *s)
{
    double before = tb_energy_compute(s).elastic;
    set_contact_diameters(s);
    double after = tb_energy_compute(s).elastic;
    s->work_growth += after - before;
}

int tb_verlet_step(tb_sim *s, tb_error *err)
{
    double disp2 = open_step(s);
    s->step++;
    double half_skin = 0.5 * s->skin;
    if (disp2 > half_skin * half_skin) {
        int rc = tb_neighbor_build(s, err);
        if (rc) return rc;
    }
    if (s->step <= s->grow_steps) grow(s);
    closing c;
    for (int t = 0; t < TB_MAX_SHARES; t++) c.bad[t] = s->n;
    tb_forces_compute_then(s, close_chunk, &c);
    int64_t bad = s->n;
    for (int t = 0; t < s->nthreads_used; t++) bad = c.bad[t] < bad ? c.bad[t] : bad;
    return tb_guard_check_found(s, bad, s->step_overlap, err);
}
