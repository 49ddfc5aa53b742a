/* The time-step limits (engine/physics/stability.c) against the velocity-Verlet
 * engine itself: a sphere resting on the wall of a still drum is a damped
 * oscillator in its normal overlap and, on a rough wall, in its transverse
 * history (sliding and rolling together). Just below the computed bound the
 * perturbation decays, just above it grows: this pins the damping term of
 * the bound and the rolling factor 3.5 of the transverse mode (without them
 * the bounds would be 1.4 and 2.2 times larger with the half-step damping
 * velocity), for either damping velocity. Then the limits of a scene by
 * hand. */
#include "check.h"
#include "scene_fixture.h"
#include "stability.h"
#include "vec3.h"

/* A sphere of diameter 1 (m = 1) at the bottom of a still drum of radius 5,
 * g = 5, at its equilibrium overlap m g / k_n plus dn, moving along the wall
 * at vt. Runs `steps` steps at dt; returns the largest |deviation| of the
 * overlap from equilibrium, or (when vt != 0) the largest slip speed, over
 * the last 100 steps, or INFINITY on a blow-up. (The slip, not the speed:
 * the push also starts the undamped rolling pendulum about the bottom.) */
static double run_rest(tb_scene sc, double dt, double dn, double vt, int steps)
{
    const double R = 5.0, a = 0.5;
    sc.dt = dt;
    tb_sim s;
    if (fixture_sim(&s, &sc, 1, 1.0)) return NAN;
    double deq = sc.gravity / sc.kn;
    s.pos[0] = (tb_vec3){0.0, -(R - a + deq + dn), 2.0};
    s.vel[0] = (tb_vec3){vt, 0.0, 0.0};
    if (fixture_start(&s)) return NAN;
    tb_error err;
    double worst = 0.0;
    for (int k = 0; k < steps; k++) {
        if (tb_verlet_step(&s, &err)) { worst = INFINITY; break; }
        double dev = fabs(-s.pos[0].y - (R - a) - deq);
        if (vt != 0.0) {
            /* slip: the contact point's speed (the wall is still) */
            tb_vec3 r = s.pos[0];
            double rho = sqrt(r.x * r.x + r.y * r.y);
            tb_vec3 n = {-r.x / rho, -r.y / rho, 0.0};
            tb_vec3 w = v3_sub(s.vel[0], v3_scale(v3_cross(s.omega[0], n), a));
            dev = sqrt(v3_dot(w, w));
        }
        if (!isfinite(dev)) { worst = INFINITY; break; }
        if (k >= steps - 100 && dev > worst) worst = dev;
    }
    tb_sim_free(&s);
    return worst;
}

/* The bound by hand: the damping enters doubled when the damping terms see
 * the predicted full-step velocity (stability.c). */
static double hand_bound(double omega0, double beta, int predicted)
{
    double b = predicted ? 2.0 * beta : beta;
    return 2.0 / (b + sqrt(b * b + omega0 * omega0));
}

static void test_normal_mode_with_damping(int predicted)
{
    tb_scene sc = fixture_scene(4.0, 10.0, 0.0, 5.0, 0.01);
    sc.damping_predicted = predicted;
    sc.gamma_n = 20.0;            /* beta = 10, omega0 = 31.6: 2/omega0 would be 0.0632 */
    fixture_friction(&sc, 0.0, 0.0);
    double dmin[TB_MAX_SPECIES] = {1.0};
    tb_stability st;
    tb_stability_compute(&sc, dmin, 0, &st);   /* one particle: the wall's modes only */
    double bound = hand_bound(sqrt(1000.0), 10.0, predicted);
    CHECK_REL(st.normal.bound, bound, 1e-12);
    CHECK(!isfinite(st.transverse.bound), "no friction, no transverse mode (%g)", st.transverse.bound);
    CHECK_REL(st.bound, bound, 1e-12);
    double dn = 1e-3;
    double below = run_rest(sc, 0.97 * bound, dn, 0.0, 3000);
    double above = run_rest(sc, 1.03 * bound, dn, 0.0, 3000);
    printf("normal mode (%s damping velocity), bound %.6f: deviation after 3000 steps %.3g at "
           "0.97, %.3g at 1.03\n", predicted ? "predicted" : "half-step", bound, below, above);
    CHECK(below < 1e-9 * dn, "below the bound the overlap must settle (%g)", below);
    CHECK(above > 10.0 * dn, "above the bound the oscillation must grow (%g)", above);
}

static void test_transverse_mode_with_rolling(int predicted)
{
    tb_scene sc = fixture_scene(4.0, 10.0, 0.0, 5.0, 0.01);
    sc.damping_predicted = predicted;
    sc.gamma_n = 1.0;
    sc.kg = 1000.0;               /* omega0 = sqrt(3.5 k_g / m) = 59.2 */
    fixture_friction(&sc, 5.0, 1000.0);   /* beta = 3.5 gamma_s / 2m = 8.75; caps never bind */
    double dmin[TB_MAX_SPECIES] = {1.0};
    tb_stability st;
    tb_stability_compute(&sc, dmin, 0, &st);
    double bound = hand_bound(sqrt(3500.0), 8.75, predicted);
    CHECK_REL(st.transverse.bound, bound, 1e-12);
    CHECK(!strcmp(st.transverse.what, "curved wall s"), "binding contact %s", st.transverse.what);
    CHECK_REL(st.bound, bound, 1e-12);
    double vt = 1e-3;
    double below = run_rest(sc, 0.97 * bound, 0.0, vt, 3000);
    double above = run_rest(sc, 1.03 * bound, 0.0, vt, 3000);
    printf("transverse mode (%s damping velocity), bound %.6f: slip speed after 3000 steps %.3g "
           "at 0.97, %.3g at 1.03\n", predicted ? "predicted" : "half-step", bound, below, above);
    CHECK(below < 1e-3 * vt, "below the bound the slip must die out (%g)", below);
    CHECK(above > 10.0 * vt, "above the bound the slip must grow (%g)", above);
}

/* The paper's contact law: the numbers of MODEL.md "Time step". */
static void test_paper_scene(void)
{
    tb_scene sc = fixture_scene(24.0, 16.0, 0.2, 5.0, 0.01);
    double d = pow(2.0, 1.0 / 6.0) - 0.2, m = d * d * d, m_eff = 0.5 * m;
    tb_stability st;
    tb_stability_from_scene(&sc, &st);
    double beta = 5.0 / (2.0 * m_eff);
    CHECK_REL(st.t_c, M_PI / sqrt(1000.0 / m_eff - beta * beta), 1e-12);
    CHECK_ABS(st.t_c, 0.0627, 1e-4);
    CHECK(!st.overdamped, "the paper's contact oscillates");
    double bw = 5.0 / (2.0 * m);
    CHECK_REL(st.t_c_wall, M_PI / sqrt(1000.0 / m - bw * bw), 1e-12);
    CHECK_REL(st.normal.bound, 2.0 / (beta + sqrt(beta * beta + 1000.0 / m_eff)), 1e-12);
    /* transverse, pair s-s: 1/m_eff = 7/m, gamma_s = 2 */
    double wt2 = 7.0 * 500.0 / m, bt = 7.0 * 2.0 / (2.0 * m);
    CHECK_REL(sqrt(wt2), 66.8, 2e-3);
    CHECK_REL(st.transverse.bound, 2.0 / (bt + sqrt(bt * bt + wt2)), 1e-12);
    CHECK(!strcmp(st.transverse.what, "pair s-s"), "binding contact %s", st.transverse.what);
    CHECK_REL(st.bound, st.transverse.bound, 0.0);
    double z = TB_STABILITY_COORDINATION;
    CHECK_REL(st.bound_z, 2.0 / (z * bt + sqrt(z * z * bt * bt + z * wt2)), 1e-12);
    CHECK(st.safety > sqrt(z), "damping makes the safety exceed sqrt(z): %g", st.safety);
    CHECK_REL(st.accuracy, st.t_c / 30.0, 0.0);
    CHECK(st.auto_dt == st.accuracy, "the accuracy bound binds for the paper: %g", st.auto_dt);
    CHECK_ABS(st.auto_dt, 0.00209, 1e-5);
    CHECK(tb_scene_auto_dt(&sc) == st.auto_dt, "the scene's auto dt");
    tb_scene pred = sc;
    pred.damping_predicted = 1;   /* the default: the bounds fall, dt = auto stays t_c/30 */
    tb_stability stp;
    tb_stability_from_scene(&pred, &stp);
    CHECK_REL(stp.transverse.bound, 2.0 / (2 * bt + sqrt(4 * bt * bt + wt2)), 1e-12);
    CHECK(stp.auto_dt == st.auto_dt, "predicted: auto %g, half %g", stp.auto_dt, st.auto_dt);

    /* overdamped normal contact: said so, and the stability bound takes over */
    tb_scene od = sc;
    od.gamma_n = 100.0;
    tb_stability_from_scene(&od, &st);
    CHECK(st.overdamped, "gamma_n 100 overdamps the lightest pair");
    CHECK_REL(st.t_c, M_PI * sqrt(m_eff / 1000.0), 1e-12);
    double bo = 100.0 / (2.0 * m_eff);
    CHECK_REL(st.normal.bound_z, 2.0 / (z * bo + sqrt(z * z * bo * bo + z * 1000.0 / m_eff)), 1e-12);
    CHECK(st.auto_dt == st.bound_z && st.auto_dt < st.accuracy, "overdamped: auto = %g", st.auto_dt);

    /* stiff k_n: t_c and the accuracy bound scale as 1/sqrt(k_n) */
    tb_scene stiff = sc;
    stiff.kn = 1e7;
    tb_stability st7;
    tb_stability_from_scene(&stiff, &st7);
    beta = 5.0 / (2.0 * m_eff);
    CHECK_REL(st7.t_c, M_PI / sqrt(1e7 / m_eff - beta * beta), 1e-12);
    CHECK(st7.auto_dt == st7.accuracy, "stiff: auto = accuracy %g", st7.auto_dt);

    /* one particle: no pair, the wall sets t_c */
    double dmin[TB_MAX_SPECIES] = {d};
    tb_stability_compute(&sc, dmin, 0, &st);
    CHECK_REL(st.t_c, st.t_c_wall, 0.0);
    CHECK(!strcmp(st.normal.what, "wall s"), "normal contact %s", st.normal.what);
}

int main(void)
{
    CHECK_REL(tb_stability_mode_bound(10.0, 0.0, 0), 0.2, 1e-15);
    CHECK_REL(tb_stability_mode_bound(10.0, 0.0, 1), 0.2, 1e-15);
    CHECK_REL(tb_stability_mode_bound(0.0, 4.0, 0), 0.25, 1e-15);   /* pure damping: 1/beta */
    CHECK_REL(tb_stability_mode_bound(0.0, 4.0, 1), 0.125, 1e-15);  /* and 1/(2 beta) */
    for (int predicted = 0; predicted <= 1; predicted++) {
        test_normal_mode_with_damping(predicted);
        test_transverse_mode_with_rolling(predicted);
    }
    test_paper_scene();
    return check_report("test_stability");
}
