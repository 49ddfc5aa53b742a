/* The transverse history u_ij: a plain sum of v^s dt that resets to zero
 * when |u| exceeds 0.1 (the spring energy it held counted as dissipated),
 * and when the pair separates; kept across neighbour-list rebuilds. */
#include "check.h"
#include "contact.h"
#include "forces.h"
#include "neighbor.h"
#include "scene_fixture.h"

int main(void)
{
    /* kernel level: constant sliding 0.3 per unit time, dt 0.01 -> 0.003 a step */
    tb_contact_params cp = {1000.0, 5.0, 500.0, 0.01, 0.01, 0};
    tb_vec3 n = {0.0, 1.0, 0.0}, w = {0.3, 0.0, 0.0}, u = {0.0, 0.0, 0.0};
    int resets = 0, first_reset = -1;
    for (int k = 1; k <= 100; k++) {
        double before = u.x;
        tb_contact_result r = tb_contact_eval(&cp, 2.0, 0.5, n, 0.02, 0.0, w, w, &u, 1);
        if (u.x == 0.0) {
            resets++;
            if (first_reset < 0) first_reset = k;
            /* the damping's work plus the spring energy held before the
             * step: the step's increment is never stored (u resets before
             * the force, which has no spring term in this step) */
            double expect = 0.5 * cp.kg * before * before - v3_dot(r.ft, w) * cp.dt;
            CHECK_REL(r.diss, expect, 1e-9);
        } else {
            CHECK_ABS(u.x, before + 0.003, 1e-15);
        }
    }
    /* |u| = 0.003 k exceeds 0.1 first at k = 34 */
    CHECK(first_reset == 34, "first reset at step %d, expected 34", first_reset);
    CHECK(resets == 2, "%d resets in 100 steps, expected 2 (k = 34, 68)", resets);

    /* in the engine: two touching spheres sliding past each other */
    double dt = 0.001;
    tb_scene sc = fixture_scene(20.0, 20.0, 0.0, 0.0, dt);
    fixture_friction(&sc, 2.0, 0.5);
    tb_sim s;
    fixture_sim(&s, &sc, 2, 1.0);
    s.pos[0] = (tb_vec3){0.0, 0.0, 10.0};
    s.pos[1] = (tb_vec3){0.0, 0.99, 10.0};
    s.vel[0].x = 0.05;
    s.vel[1].x = -0.05;
    CHECK(fixture_start(&s) == 0, "prepare");
    CHECK(s.pairs.n == 1, "one pair in the list (%lld)", (long long)s.pairs.n);
    tb_error err;
    for (int k = 0; k < 10; k++) CHECK(tb_verlet_step(&s, &err) == 0, "step: %s", err.msg);
    tb_vec3 u_before = s.pairs.u[0];
    CHECK(u_before.x > 0.0005, "history must build up (u.x = %g)", u_before.x);
    /* a rebuild keeps it */
    CHECK(tb_neighbor_build(&s, &err) == 0, "rebuild");
    CHECK(s.pairs.n == 1 && s.pairs.u[0].x == u_before.x && s.pairs.u[0].y == u_before.y,
          "the history must survive a neighbour-list rebuild");
    /* pull them apart (within the skin): the history resets, its energy dissipated */
    s.pos[1].y = 1.1;
    double diss0 = s.dissipated;
    tb_forces_compute(&s);
    CHECK(s.pairs.n == 1, "still a neighbour");
    CHECK(s.pairs.u[0].x == 0.0 && s.pairs.u[0].y == 0.0 && s.pairs.u[0].z == 0.0,
          "separation must reset the history");
    CHECK_REL(s.dissipated - diss0, 0.5 * sc.kg * v3_dot(u_before, u_before), 1e-12);
    tb_sim_free(&s);
    return check_report("test_history_reset");
}
