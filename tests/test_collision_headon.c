/* A binary head-on collision against the linear spring-dashpot solution of
 * Eq. 1 (unclamped): e = exp(-beta pi / omega_d), t_c = pi / omega_d, with
 * beta = gamma_n / 2 m_eff, omega_d = sqrt(k_n / m_eff - beta^2). */
#include "check.h"
#include "scene_fixture.h"

/* Returns e / e_exact - 1. predicted: [run] damping_velocity. */
static double collide(double d1, double d2, double dt_fraction, int predicted)
{
    double m1 = d1 * d1 * d1, m2 = d2 * d2 * d2, meff = m1 * m2 / (m1 + m2);
    double kn = 1000.0, gn = 5.0;
    double beta = gn / (2.0 * meff), wd = sqrt(kn / meff - beta * beta);
    double tc = M_PI / wd, e_exact = exp(-beta * tc);

    tb_scene sc = fixture_scene(40.0, 40.0, 0.0, 0.0, tc * dt_fraction);
    sc.damping_predicted = predicted;
    /* friction on: a head-on impact must not feel it */
    tb_sim s;
    double v0 = 1.0;
    fixture_headon(&s, &sc, d1, d2, v0);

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
    printf("d %.3f/%.3f dt = t_c/%.0f, damping velocity %s: e %.6f (exact %.6f), t_c %.6f (exact %.6f)\n",
           d1, d2, 1.0 / dt_fraction, predicted ? "predicted" : "half", e, e_exact, tmeas, tc);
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
    return e / e_exact - 1.0;
}

int main(void)
{
    double ds = pow(2.0, 1.0 / 6.0);
    for (int pred = 0; pred < 2; pred++) {
        collide(ds - 0.2, ds - 0.2, 1.0 / 100.0, pred);    /* the lightest pair */
        collide(2 * ds, ds - 0.2, 1.0 / 100.0, pred);      /* big on small */
        collide(ds, ds, 1.0 / 200.0, pred);
    }
    /* the order in dt of the restitution error: halving dt divides it by 2
     * with half-step damping velocities, by 4 with predicted ones */
    double h50 = collide(ds - 0.2, ds - 0.2, 1.0 / 50.0, 0), h100 = collide(ds - 0.2, ds - 0.2, 1.0 / 100.0, 0);
    double p50 = collide(ds - 0.2, ds - 0.2, 1.0 / 50.0, 1), p100 = collide(ds - 0.2, ds - 0.2, 1.0 / 100.0, 1);
    printf("error ratio dt/(dt/2): half %.2f, predicted %.2f\n", h50 / h100, p50 / p100);
    CHECK(h50 / h100 > 1.7 && h50 / h100 < 2.3, "half-step damping: first order expected");
    CHECK(p50 / p100 > 3.3 && p50 / p100 < 4.7, "predicted damping velocity: second order expected");
    /* the default's accuracy at the default step (t_c / 30): within 0.3 % */
    CHECK_ABS(collide(ds - 0.2, ds - 0.2, 1.0 / 30.0, 1), 0.0, 0.003);
    return check_report("test_collision_headon");
}
