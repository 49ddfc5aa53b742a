#include "wall.h"

#include <math.h>

#include "contact_geometry.h"

/* Particle p against a boundary it touches (wg: contact_geometry.h): the
 * contact law with the boundary as the partner j of infinite mass, the
 * particle's own species for gamma_s and mu, and p's history u with that
 * boundary (NULL when not kept). v, om: the motion the law advances u
 * with; vd, omd: the damping's (NULL: the same). advance = 1: a Verlet
 * step of cp->dt (u stepped, diss and work over the step); 0: ARKODE's
 * rates (u the state's, diss and work as powers). Adds to *acc. */
TB_INLINE tb_contact_result boundary_contact(const tb_sim *s, const tb_contact_params *cp,
                                             int advance, int64_t p, const tb_wall_geom *wg,
                                             tb_vec3 v, tb_vec3 om, const tb_vec3 *vd,
                                             const tb_vec3 *omd, tb_vec3 *u, tb_wall_result *acc)
{
    const tb_scene *sc = &s->scene;
    int c = s->species[p];
    double a = 0.5 * s->dcontact[p];
    tb_vec3 n = wg->g.n, vb = wg->vb;
    tb_vec3 w = tb_wall_contact_velocity(v, om, a, n, vb);
    tb_vec3 wd = vd ? tb_wall_contact_velocity(*vd, *omd, a, n, vb) : w;
    double vn = v3_dot(n, wd);
    tb_contact_result r = tb_contact_law(cp, sc->gamma_s_pair[c][c], sc->mu_pair[c][c], n,
                                         wg->g.delta, vn, w, wd, u, wg->rough && s->has_transverse,
                                         u != NULL, advance);
    acc->f = v3_add(acc->f, r.f);
    acc->torque = v3_add(acc->torque, tb_contact_torque(a, v3_cross(n, r.ft)));
    acc->diss += r.diss;
    /* only the transverse force works: the boundary moves along its surface */
    double power = v3_dot(r.ft, vb);
    acc->work += advance ? power * cp->dt : power;
    double ov = wg->g.delta / s->dcontact[p];
    if (ov > acc->overlap) acc->overlap = ov;
    return r;
}

tb_contact_result tb_boundary_contact(const tb_sim *s, const tb_contact_params *cp, int advance,
                                      int64_t p, const tb_wall_geom *wg, tb_vec3 v, tb_vec3 om,
                                      const tb_vec3 *vd, const tb_vec3 *omd, tb_vec3 *u,
                                      tb_wall_result *acc)
{
    return boundary_contact(s, cp, advance, p, wg, v, om, vd, omd, u, acc);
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
    /* the damping terms see the predicted full-step velocities when the
     * scene asks for them */
    const tb_vec3 *vd = s->vel_damp ? &s->vel_damp[p] : NULL;
    const tb_vec3 *omd = s->vel_damp ? &s->omega_damp[p] : NULL;
    if (wg.touching) boundary_contact(s, cp, 1, p, &wg, s->vel[p], s->omega[p], vd, omd, u, acc);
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
