#include "energy.h"

#include <math.h>
#include <stdlib.h>

#include "contact_geometry.h"
#include "forces.h"
#include "wall.h"

/* Elastic energy of pair k at the current positions. */
static double pair_elastic(const tb_sim *s, int64_t k)
{
    const tb_pairlist *pl = &s->pairs;
    int32_t i = pl->i[k], j = pl->j[k];
    tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
    double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
    double e = 0.0;
    if (tb_pair_touching(r, dij)) e = tb_normal_energy(s->scene.kn, tb_pair_geometry(r, dij).delta);
    if (pl->u) e += tb_history_energy(s->scene.kg, pl->u[k]);
    return e;
}

tb_energy tb_energy_compute(const tb_sim *s)
{
    tb_energy e = {0, 0, 0, 0};
    int64_t n = s->n;
    double *tmp = malloc(((size_t)n + 1) * 4 * sizeof *tmp);
    if (!tmp) return e;   /* diagnostics only: report zeros rather than fail */
    double *ke = tmp, *re = tmp + n, *pe = tmp + 2 * n, *el = tmp + 3 * n;
    const tb_pairlist *pl = &s->pairs;
#pragma omp parallel for schedule(static) if (n > TB_PARALLEL_MIN)
    for (int64_t p = 0; p < n; p++) {
        tb_vec3 v = s->vel[p], w = s->omega[p];
        double I = 1.0 / s->inv_inertia[p];
        ke[p] = 0.5 * s->mass[p] * v3_dot(v, v);
        re[p] = 0.5 * I * v3_dot(w, w);
        pe[p] = s->mass[p] * s->scene.gravity * s->pos[p].y;
        double epair = 0.0;
        /* each pair counted at its i */
        for (int64_t k = pl->istart[p]; k < pl->istart[p + 1]; k++) epair += pair_elastic(s, k);
        el[p] = epair + tb_wall_elastic_energy(s, p);
    }
    e.kinetic = tb_det_sum(ke, n);
    e.rotational = tb_det_sum(re, n);
    e.potential = tb_det_sum(pe, n);
    e.elastic = tb_det_sum(el, n);
    free(tmp);
    return e;
}

double tb_energy_scale(const tb_sim *s)
{
    double msum = 0.0;
    for (int64_t p = 0; p < s->n; p++) msum += s->mass[p];
    double g = s->scene.gravity > 0.0 ? s->scene.gravity : 1.0;
    /* N m_mean g D = M g D; without gravity, take g = 1 so the scale stays > 0 */
    return msum * g * s->scene.diameter;
}

double tb_energy_total(tb_energy e) { return e.kinetic + e.rotational + e.potential + e.elastic; }

double tb_energy_residual(double d_energy, double d_work_wall, double d_work_growth,
                          double d_dissipated, double scale)
{
    return (d_energy - d_work_wall - d_work_growth + d_dissipated) / scale;
}
