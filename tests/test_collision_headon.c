/* A binary head-on collision against the linear spring-dashpot solution of
 * Eq. 1 (unclamped): e = exp(-beta pi / omega_d), t_c = pi / omega_d, with
 * beta = gamma_n / 2 m_eff, omega_d = sqrt(k_n / m_eff - beta^2). */
#include "check.h"
#include "scene_fixture.h"

static void collide(double d1, double d2, double dt_fraction)
{
    double m1 = d1 * d1 * d1, m2 = d2 * d2 * d2, meff = m1 * m2 / (m1 + m2);
    double kn = 1000.0, gn = 5.0;
    double beta = gn / (2.0 * meff), wd = sqrt(kn / meff - beta * beta);
    double tc = M_PI / wd, e_exact = exp(-beta * tc);

    tb_scene sc = fixture_scene(40.0, 40.0, 0.0, 0.0, tc * dt_fraction);
    /* friction on: a head-on impact must not feel it */
    tb_sim s;
    fixture_sim(&s, &sc, 2, d1);
    s.diameter[1] = s.dcontact[1] = d2;
    tb_sim_set_masses(&s);
    double v0 = 1.0;
    s.pos[0] = (tb_vec3){0.0, 0.0, 20.0 - 0.5 * d1 - 0.05};
    s.pos[1] = (tb_vec3){0.0, 0.0, 20.0 + 0.5 * d2 + 0.05};
    s.vel[0].z = v0 * m2 / (m1 + m2);
    s.vel[1].z = -v0 * m1 / (m1 + m2);
    fixture_start(&s);

    tb_error err;
    int64_t in_contact = 0, first = -1, last = -1;
    for (int k = 0; k < 20000; k++) {
        CHECK(tb_verlet_step(&s, &err) == 0, "step failed: %s", err.msg);
        double gap = (s.pos[1].z - s.pos[0].z) - 0.5 * (d1 + d2);
        if (gap < 0.0) {
            in_contact++;
            if (first < 0) first = s.step;
            last = s.step;
        } else if (first >= 0) {
            break;
        }
    }
    double vrel = s.vel[1].z - s.vel[0].z;
    double e = vrel / v0;
    /* contact measured in whole steps: resolution dt */
    double tmeas = (double)(last - first + 1) * s.dt;
    printf("d %.3f/%.3f dt = t_c/%.0f: e %.6f (exact %.6f), t_c %.6f (exact %.6f)\n", d1, d2,
           1.0 / dt_fraction, e, e_exact, tmeas, tc);
    CHECK_REL(e, e_exact, 0.005);
    CHECK_ABS(tmeas, tc, 1.01 * s.dt);
    CHECK(in_contact == last - first + 1, "contact must be one interval");
    /* momentum is conserved exactly up to rounding */
    double pz = s.mass[0] * s.vel[0].z + s.mass[1] * s.vel[1].z;
    CHECK_ABS(pz, 0.0, 1e-12);
    /* no transverse motion or spin from a head-on impact */
    CHECK(s.vel[0].x == 0.0 && s.vel[0].y == 0.0 && s.omega[0].x == 0.0 && s.omega[0].y == 0.0,
          "head-on impact produced transverse motion");
    tb_sim_free(&s);
}

int main(void)
{
    double ds = pow(2.0, 1.0 / 6.0);
    collide(ds - 0.2, ds - 0.2, 1.0 / 100.0);    /* the lightest pair */
    collide(2 * ds, ds - 0.2, 1.0 / 100.0);      /* big on small */
    collide(ds, ds, 1.0 / 200.0);
    return check_report("test_collision_headon");
}
