#include "wall.h"

#include <math.h>

/* One boundary contact of particle p: n points from the boundary to the
 * particle, vb is the boundary's velocity at the contact point. */
static void boundary_contact(const tb_sim *s, const tb_contact_params *cp, int64_t p,
                             tb_vec3 n, double delta, tb_vec3 vb, tb_vec3 *u, int rough,
                             tb_wall_result *acc)
{
    const tb_scene *sc = &s->scene;
    int c = s->species[p];
    double a = 0.5 * s->dcontact[p];
    /* contact point moves at v_p + omega_p x (-a n); the damping terms see
     * the predicted full-step velocities when the scene asks for them */
    tb_vec3 w = v3_sub(v3_sub(s->vel[p], v3_scale(v3_cross(s->omega[p], n), a)), vb);
    tb_vec3 wd = w;
    if (s->vel_damp)
        wd = v3_sub(v3_sub(s->vel_damp[p], v3_scale(v3_cross(s->omega_damp[p], n), a)), vb);
    double vn = v3_dot(n, wd);
    tb_contact_result r = tb_contact_eval(cp, sc->gamma_s_pair[c][c], sc->mu_pair[c][c], n, delta,
                                          vn, w, wd, u, rough && s->has_transverse);
    acc->f = v3_add(acc->f, r.f);
    /* the transverse force acts at -a n from the centre */
    acc->torque = v3_add(acc->torque, v3_scale(v3_cross(n, r.ft), -a));
    acc->diss += r.diss;
    /* only the transverse force works: the boundary moves along its surface */
    acc->work += v3_dot(r.ft, vb) * cp->dt;
    double ov = delta / s->dcontact[p];
    if (ov > acc->overlap) acc->overlap = ov;
}

static inline void reset_history(tb_vec3 *u, double kg, double *diss)
{
    if (u && (u->x != 0.0 || u->y != 0.0 || u->z != 0.0)) {
        *diss += 0.5 * kg * v3_dot(*u, *u);
        *u = v3(0.0, 0.0, 0.0);
    }
}

tb_wall_result tb_wall_forces(tb_sim *s, const tb_contact_params *cp, int64_t p)
{
    const tb_scene *sc = &s->scene;
    tb_wall_result acc = {{0, 0, 0}, {0, 0, 0}, 0.0, 0.0, 0.0};
    tb_vec3 r = s->pos[p];
    double a = 0.5 * s->dcontact[p];
    double R = 0.5 * sc->diameter;
    double omega = sc->omega;

    /* curved wall: most particles are well inside, known without a root
     * (the margin keeps the exact test's answer for those it skips) */
    double rho2 = r.x * r.x + r.y * r.y;
    double inner = R - a;
    tb_vec3 *uw = s->wall_u ? &s->wall_u[p] : NULL;
    double rho = inner > 0.0 && rho2 < inner * inner * (1.0 - 1e-12) ? 0.0 : sqrt(rho2);
    double delta = rho + a - R;
    if (rho > 0.0 && delta > 0.0) {
        tb_vec3 rhat = v3(r.x / rho, r.y / rho, 0.0);
        tb_vec3 n = v3(-rhat.x, -rhat.y, 0.0);
        tb_vec3 vb = v3(-omega * R * rhat.y, omega * R * rhat.x, 0.0);  /* omega z x R rho_hat */
        boundary_contact(s, cp, p, n, delta, vb, uw, sc->wall_rough, &acc);
    } else {
        reset_history(uw, cp->kg, &acc.diss);
    }

    /* end plates; a rough plate turns with the drum: omega z x (x, y, 0) */
    tb_vec3 vplate = v3(-omega * r.y, omega * r.x, 0.0);
    for (int side = 0; side < 2; side++) {
        double d = side == 0 ? a - r.z : r.z + a - sc->length;
        tb_vec3 *up = s->plate_u[side] ? &s->plate_u[side][p] : NULL;
        if (d > 0.0) {
            tb_vec3 n = v3(0.0, 0.0, side == 0 ? 1.0 : -1.0);
            boundary_contact(s, cp, p, n, d, sc->end_plates_rough ? vplate : v3(0, 0, 0), up,
                             sc->end_plates_rough, &acc);
        } else {
            reset_history(up, cp->kg, &acc.diss);
        }
    }
    return acc;
}

double tb_wall_elastic_energy(const tb_sim *s, int64_t p)
{
    const tb_scene *sc = &s->scene;
    tb_vec3 r = s->pos[p];
    double a = 0.5 * s->dcontact[p];
    double R = 0.5 * sc->diameter;
    double e = 0.0;
    double rho = sqrt(r.x * r.x + r.y * r.y);
    double d[3] = {rho + a - R, a - r.z, r.z + a - sc->length};
    for (int k = 0; k < 3; k++)
        if (d[k] > 0.0) e += 0.5 * sc->kn * d[k] * d[k];
    const tb_vec3 *u[3] = {s->wall_u, s->plate_u[0], s->plate_u[1]};
    for (int k = 0; k < 3; k++)
        if (u[k]) e += 0.5 * sc->kg * v3_dot(u[k][p], u[k][p]);
    return e;
}
