/* ARKODE on a binary head-on collision against the linear spring-dashpot
 * solution of Eq. 1 (unclamped): e = exp(-beta pi / omega_d), with
 * beta = gamma_n / 2 m_eff, omega_d = sqrt(k_n / m_eff - beta^2); and the
 * energy balance closes: the kinetic energy lost is the dissipation the
 * integrator accumulated from the contact's power. */
#include "arkode.h"
#include "check.h"
#include "energy.h"
#include "scene_fixture.h"

static void collide(double d1, double d2, double rtol, double e_tol)
{
    double m1 = d1 * d1 * d1, m2 = d2 * d2 * d2, meff = m1 * m2 / (m1 + m2);
    double kn = 1000.0, gn = 5.0;
    double beta = gn / (2.0 * meff), wd = sqrt(kn / meff - beta * beta);
    double tc = M_PI / wd, e_exact = exp(-beta * tc);

    /* sampling interval t_c/20: it only decides how finely the contact time is seen */
    tb_scene sc = fixture_scene(40.0, 40.0, 0.0, 0.0, tc / 20.0);
    tb_sim s;
    double v0 = 1.0;
    fixture_headon(&s, &sc, d1, d2, v0);
    double e0 = tb_energy_compute(&s).kinetic;

    tb_arkode_opts o = {rtol, 1e-3 * rtol, -1};
    tb_arkode *a;
    tb_error err;
    CHECK(tb_arkode_create(&a, &s, &o, &err) == 0, "create: %s", err.msg);
    int64_t first = -1, last = -1;
    for (int k = 0; k < 2000; k++) {
        CHECK(tb_arkode_step(a, &s, &err) == 0, "step failed: %s", err.msg);
        double gap = (s.pos[1].z - s.pos[0].z) - 0.5 * (d1 + d2);
        if (gap < 0.0) {
            if (first < 0) first = s.step;
            last = s.step;
        } else if (first >= 0) {
            break;
        }
    }
    tb_arkode_stats st;
    tb_arkode_get_stats(a, &st);
    double e = (s.vel[1].z - s.vel[0].z) / v0;
    double tmeas = (double)(last - first + 1) * s.dt;
    tb_energy en = tb_energy_compute(&s);
    double balance = (en.kinetic + en.elastic - e0 + s.dissipated) / e0;
    printf("d %.3f/%.3f rtol %g: e %.9f (exact %.9f), t_c %.5f (exact %.5f), balance %.2e, "
           "%ld steps, %ld rhs\n", d1, d2, rtol, e, e_exact, tmeas, tc, balance, st.steps,
           st.rhs_evals);
    CHECK_REL(e, e_exact, e_tol);
    CHECK_ABS(tmeas, tc, 1.01 * s.dt);
    CHECK_ABS(balance, 0.0, 10.0 * e_tol);
    double pz = s.mass[0] * s.vel[0].z + s.mass[1] * s.vel[1].z;
    CHECK_ABS(pz, 0.0, 1e-12);
    CHECK(s.vel[0].x == 0.0 && s.omega[0].x == 0.0 && s.omega[0].y == 0.0,
          "head-on impact produced transverse motion");
    tb_arkode_free(a);
    tb_sim_free(&s);
}

int main(void)
{
    double ds = pow(2.0, 1.0 / 6.0);
    collide(ds - 0.2, ds - 0.2, 1e-10, 1e-6);   /* the lightest pair, a reference */
    collide(2 * ds, ds - 0.2, 1e-10, 1e-6);     /* big on small */
    collide(ds, ds, 1e-5, 1e-3);                /* a loose tolerance stays near */
    return check_report("test_arkode_collision");
}
