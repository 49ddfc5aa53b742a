/* One sphere dropped at rest at the bottom of the rotating drum: the rough
 * wall drags and spins it until it rolls without slip, its contact point
 * moving with the wall: spin omega R / a about +z at the bottom. The model
 * has no rolling resistance, so the rolling (pendulum) oscillation about the
 * bottom that the start excites decays only slowly: the test asserts no slip
 * at the end, and the bottom and omega R / a as the averages over the last
 * stretch (several pendulum periods). */
#include "check.h"
#include "scene_fixture.h"
#include "vec3.h"

int main(void)
{
    double dt = 0.001, d = 1.0, g = 5.0, omega = 0.2, R = 5.0;
    tb_scene sc = fixture_scene(4.0, 2.0 * R, omega, g, dt);
    fixture_friction(&sc, 10.0, 0.5);
    tb_sim s;
    fixture_sim(&s, &sc, 1, d);
    double a = 0.5 * d;
    s.pos[0] = (tb_vec3){0.0, -(R - a), 2.0};
    CHECK(fixture_start(&s) == 0, "prepare");
    tb_error err;
    /* averages over whole pendulum periods: between the first and the last
     * upward zero crossing of the angle inside the window */
    double max_angle = 0.0, sum_spin = 0.0, sum_angle = 0.0, max_slip = 0.0, prev_angle = 0.0;
    double spin_at_first = 0.0, angle_at_first = 0.0, spin_at_last = 0.0, angle_at_last = 0.0;
    long n_at_first = -1, n_at_last = -1, nsum = 0;
    int total = 200000, window = 60000;   /* the last 60 time units averaged */
    for (int k = 0; k < total; k++) {
        CHECK(tb_verlet_step(&s, &err) == 0, "step: %s", err.msg);
        double ang = atan2(s.pos[0].x, -s.pos[0].y);
        if (fabs(ang) > max_angle) max_angle = fabs(ang);
        if (k >= total - window) {
            if (prev_angle < 0.0 && ang >= 0.0) {
                if (n_at_first < 0) {
                    n_at_first = nsum; spin_at_first = sum_spin; angle_at_first = sum_angle;
                }
                n_at_last = nsum; spin_at_last = sum_spin; angle_at_last = sum_angle;
            }
            sum_spin += s.omega[0].z;
            sum_angle += ang;
            nsum++;
            /* slip: contact point velocity minus the wall's (MODEL.md's w) */
            double rho = sqrt(s.pos[0].x * s.pos[0].x + s.pos[0].y * s.pos[0].y);
            tb_vec3 rh = {s.pos[0].x / rho, s.pos[0].y / rho, 0.0}, nn = {-rh.x, -rh.y, 0.0};
            tb_vec3 w = v3_sub(s.vel[0], v3_scale(v3_cross(s.omega[0], nn), a));
            w = v3_sub(w, v3(-omega * R * rh.y, omega * R * rh.x, 0.0));
            double slip = sqrt(v3_dot(w, w));
            if (slip > max_slip) max_slip = slip;
        }
        prev_angle = ang;
    }
    double expect = omega * R / a;
    CHECK(n_at_last > n_at_first + 1000, "the window must hold whole periods");
    double mean_spin = (spin_at_last - spin_at_first) / (double)(n_at_last - n_at_first);
    double mean_angle = (angle_at_last - angle_at_first) / (double)(n_at_last - n_at_first);
    printf("over the last %.0f of %.0f time units: mean spin %.6f (omega R/a = %.6f), mean "
           "angle %.4f rad (largest %.4f), largest slip %.2e (wall speed %.2f)\n",
           window * dt, total * dt, mean_spin, expect, mean_angle, max_angle, max_slip,
           omega * R);
    CHECK_REL(mean_spin, expect, 1e-3);
    CHECK(fabs(mean_angle) < 0.01, "the sphere must sit at the bottom (mean angle %.4f rad)",
          mean_angle);
    CHECK(max_slip < 1e-3 * omega * R, "it must roll without slip (slip %.3g)", max_slip);
    CHECK(max_angle > 0.02, "the drum must first carry it up (%.4f rad)", max_angle);
    CHECK(fabs(s.pos[0].z - 2.0) < 1e-9, "no axial motion");
    tb_sim_free(&s);
    return check_report("test_drum_single");
}
