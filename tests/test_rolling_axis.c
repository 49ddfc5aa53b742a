/* A sphere sliding along the axis on the rough wall of a drum at rest: the
 * friction of Eq. 2 spins it up until it rolls. Angular momentum about the
 * contact point is conserved, so it rolls at 5/7 of its initial speed with
 * spin v/a about the x axis. */
#include "check.h"
#include "scene_fixture.h"

int main(void)
{
    double dt = 0.0005, d = 1.0, g = 5.0, v0 = 1.0;
    tb_scene sc = fixture_scene(60.0, 10.0, 0.0, g, dt);
    fixture_friction(&sc, 10.0, 0.5);
    tb_sim s;
    fixture_sim(&s, &sc, 1, d);
    double R = 5.0, a = 0.5 * d;
    double delta_eq = s.mass[0] * g / sc.kn;
    s.pos[0] = (tb_vec3){0.0, -(R - a + delta_eq), 5.0};
    s.vel[0].z = v0;
    CHECK(fixture_start(&s) == 0, "prepare");
    tb_error err;
    double slip_end = -1.0;
    for (int k = 0; k < 12000; k++) {
        CHECK(tb_verlet_step(&s, &err) == 0, "step: %s", err.msg);
        /* the contact point at -a y_hat moves at v_z + (omega x (-a y_hat))_z */
        double slip = s.vel[0].z - a * s.omega[0].x;
        if (slip_end < 0.0 && fabs(slip) < 1e-3 * v0)
            slip_end = tb_sim_time(&s);
    }
    double v = s.vel[0].z, spin = s.omega[0].x;
    printf("after %.1f time units: v %.6f (5/7 v0 = %.6f), a*spin %.6f, slip ended at t %.3f\n",
           tb_sim_time(&s), v, 5.0 / 7.0 * v0, a * spin, slip_end);
    CHECK_REL(v, 5.0 / 7.0 * v0, 0.01);
    CHECK_REL(a * spin, v, 0.01);
    CHECK(slip_end > 0.0 && slip_end < 1.0, "sliding must end early (t %.3f)", slip_end);
    CHECK(fabs(s.vel[0].x) < 1e-9 && fabs(s.omega[0].z) < 1e-9, "no sideways motion");
    tb_sim_free(&s);
    return check_report("test_rolling_axis");
}
