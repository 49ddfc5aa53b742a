/* Scenes built in code for the physics tests: the paper's contact model in a
 * drum of the given size, with one species of small particles unless a test
 * changes it. */
#ifndef TB_SCENE_FIXTURE_H
#define TB_SCENE_FIXTURE_H

#include <math.h>
#include <string.h>

#include "pairlist.h"
#include "scene.h"
#include "sim.h"
#include "verlet.h"

static inline tb_scene fixture_scene(double length, double diameter, double omega, double g,
                                     double dt)
{
    tb_scene sc;
    memset(&sc, 0, sizeof sc);
    strcpy(sc.path, "fixture");
    sc.length = length;
    sc.diameter = diameter;
    sc.omega = omega;
    sc.gravity = g;
    sc.wall_rough = 1;
    sc.end_plates_rough = 0;
    sc.kn = 1000.0;
    sc.gamma_n = 5.0;
    sc.kg = 500.0;
    sc.history_reset = 0.1;
    sc.nspecies = 1;
    strcpy(sc.species[0].name, "s");
    sc.species[0].diameter = pow(2.0, 1.0 / 6.0);
    sc.species[0].spread = 0.2;
    sc.species[0].gamma_s = 2.0;
    sc.species[0].mu = 0.1;
    sc.species[0].volume_share = 1.0;
    sc.gamma_s_pair[0][0] = 2.0;
    sc.mu_pair[0][0] = 0.1;
    sc.dt = dt;
    sc.revolutions = 1;
    return sc;
}

/* Sets species 0's friction (gamma_s, mu) in the pair tables too. */
static inline void fixture_friction(tb_scene *sc, double gamma_s, double mu)
{
    sc->species[0].gamma_s = gamma_s;
    sc->species[0].mu = mu;
    sc->gamma_s_pair[0][0] = gamma_s;
    sc->mu_pair[0][0] = mu;
}

/* n particles of diameter d at rest at the origin; the caller places them. */
static inline int fixture_sim(tb_sim *s, const tb_scene *sc, int64_t n, double d)
{
    if (tb_sim_create(s, sc, n, NULL)) return -1;
    for (int64_t p = 0; p < n; p++) {
        s->id[p] = (int32_t)p;
        s->species[p] = 0;
        s->diameter[p] = d;
        s->dcontact[p] = d;
    }
    tb_sim_set_masses(s);
    return 0;
}

/* Builds the derived structures and the forces at step 0, as init does. */
static inline int fixture_start(tb_sim *s)
{
    tb_error err;
    if (tb_verlet_prepare(s, &err)) return -1;
    tb_verlet_initial_forces(s);
    return 0;
}

/* Two spheres of diameters d1 (below) and d2 on the axis of a 40 x 40 drum
 * scene, 0.1 apart at z = 20, approaching at v0 with zero total momentum. */
static inline int fixture_headon(tb_sim *s, const tb_scene *sc, double d1, double d2, double v0)
{
    if (fixture_sim(s, sc, 2, d1)) return -1;
    s->diameter[1] = s->dcontact[1] = d2;
    tb_sim_set_masses(s);
    double m1 = s->mass[0], m2 = s->mass[1];
    s->pos[0] = (tb_vec3){0.0, 0.0, 20.0 - 0.5 * d1 - 0.05};
    s->pos[1] = (tb_vec3){0.0, 0.0, 20.0 + 0.5 * d2 + 0.05};
    s->vel[0].z = v0 * m2 / (m1 + m2);
    s->vel[1].z = -v0 * m1 / (m1 + m2);
    return fixture_start(s);
}

#endif
