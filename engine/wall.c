#include "wall.h"

#include <math.h>

#include "contact_geometry.h"

/* Particle p against boundary b (contact_geometry.h): the contact law with
 * the boundary as the partner j of infinite mass, the particle's own
 * species for gamma_s and mu, and p's history with that boundary. */
TB_INLINE void boundary_contact(const tb_sim *s, const tb_contact_params *cp, int64_t p,
                                tb_vec3 n, double delta, tb_vec3 vb, int rough, tb_vec3 *u,
                                tb_wall_result *acc)
{
    const tb_scene *sc = &s->scene;
    int c = s->species[p];
    double a = 0.5 * s->dcontact[p];
    /* the damping terms see the predicted full-step velocities when the
     * scene asks for them */
    tb_vec3 w = tb_wall_contact_velocity(s->vel[p], s->omega[p], a, n, vb);
    tb_vec3 wd = w;
    if (s->vel_damp) wd = tb_wall_contact_velocity(s->vel_damp[p], s->omega_damp[p], a, n, vb);
    double vn = v3_dot(n, wd);
    tb_contact_result r = tb_contact_law(cp, sc->gamma_s_pair[c][c], sc->mu_pair[c][c], n,
                                         delta, vn, w, wd, u, rough && s->has_transverse,
                                         u != NULL, 1);
    acc->f = v3_add(acc->f, r.f);
    acc->torque = v3_add(acc->torque, tb_contact_torque(a, v3_cross(n, r.ft)));
    acc->diss += r.diss;
    /* only the transverse force works: the boundary moves along its surface */
    acc->work += v3_dot(r.ft, vb) * cp->dt;
    double ov = delta / s->dcontact[p];
    if (ov > acc->overlap) acc->overlap = ov;
}

/* p's history with boundary b, when kept. */
static inline tb_vec3 *wall_history(const tb_sim *s, int b, int64_t p)
{
    tb_vec3 *u = b == TB_WALL_CURVED ? s->wall_u : s->plate_u[b - TB_WALL_PLATE0];
    return u ? &u[p] : NULL;
}

/* Boundary b's contact with p, or its separation reset. */
static inline void wall_contact(tb_sim *s, const tb_contact_params *cp, int64_t p, int b,
                                tb_wall_geom wg, tb_wall_result *acc)
{
    tb_vec3 *u = wall_history(s, b, p);
    if (wg.touching) boundary_contact(s, cp, p, wg.g.n, wg.g.delta, wg.vb, wg.rough, u, acc);
    tb_wall_separate(&wg, u, cp->kg, &acc->diss);
}

tb_wall_result tb_wall_forces(tb_sim *s, const tb_contact_params *cp, int64_t p)
{
    tb_wall_result acc = {{0, 0, 0}, {0, 0, 0}, 0.0, 0.0, 0.0};
    tb_vec3 r = s->pos[p];
    double a = 0.5 * s->dcontact[p];
    wall_contact(s, cp, p, TB_WALL_CURVED, tb_curved_wall_geometry(&s->scene, r, a), &acc);
    for (int side = 0; side < 2; side++)
        wall_contact(s, cp, p, TB_WALL_PLATE0 + side, tb_end_plate_geometry(&s->scene, side, r, a),
                     &acc);
    return acc;
}

double tb_wall_elastic_energy(const tb_sim *s, int64_t p)
{
    const tb_scene *sc = &s->scene;
    tb_vec3 r = s->pos[p];
    double a = 0.5 * s->dcontact[p];
    double e = 0.0;
    for (int b = 0; b < TB_NWALLS; b++) {
        tb_wall_geom wg = tb_wall_geometry(sc, b, r, a);
        if (wg.touching) e += tb_normal_energy(sc->kn, wg.g.delta);
    }
    const tb_vec3 *u[TB_NWALLS] = {s->wall_u, s->plate_u[0], s->plate_u[1]};
    for (int b = 0; b < TB_NWALLS; b++)
        if (u[b]) e += tb_history_energy(sc->kg, u[b][p]);
    return e;
}
