/* Allocation of the state, and the clock: steps, time and revolutions. */
#include "sim.h"

#include <math.h>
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
    free(s->cell_start); free(s->cell_items); free(s->cell_of); free(s->pair_count);
    free(s->cell_xyzd);
    free(s->nb_scratch);
    free(s->p_diss); free(s->p_work); free(s->p_overlap);
    free(s->segments);
    tb_pairlist_free(&s->pairs);
    tb_pairlist_free(&s->pairs_prev);
    memset(s, 0, sizeof *s);
}

int64_t tb_sim_rev_end_step(const tb_sim *s, int64_t k)
{
    double period = 2.0 * M_PI / s->scene.omega;
    return (int64_t)ceil((double)k * period / s->dt);
}

int64_t tb_sim_revs_done(const tb_sim *s)
{
    if (s->scene.omega <= 0.0) return 0;
    /* the largest k whose end step has been reached; start from the estimate
     * and correct it so that the answer agrees with tb_sim_rev_end_step */
    double period = 2.0 * M_PI / s->scene.omega;
    int64_t k = (int64_t)floor((double)s->step * s->dt / period);
    if (k < 0) k = 0;
    while (k > 0 && tb_sim_rev_end_step(s, k) > s->step) k--;
    while (tb_sim_rev_end_step(s, k + 1) <= s->step) k++;
    return k;
}

double tb_sim_time(const tb_sim *s)
{
    return (double)s->step * s->dt;
}
