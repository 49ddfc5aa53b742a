/* Smooth end plates act through Eq. 1 only: a spinning sphere hitting a plate
 * obliquely keeps its velocity along the plate and its spin exactly, and
 * rebounds along the axis with the restitution of Eq. 1. */
#include "check.h"
#include "scene_fixture.h"

int main(void)
{
    double dt = 0.0005, d = 1.0;
    tb_scene sc = fixture_scene(10.0, 10.0, 0.2, 0.0, dt);
    fixture_friction(&sc, 10.0, 0.5);
    tb_sim s;
    fixture_sim(&s, &sc, 2, d);
    s.pos[0] = (tb_vec3){0.0, 0.0, 0.6};   /* heads for z = 0 */
    s.vel[0] = (tb_vec3){0.3, -0.2, -1.0};
    s.omega[0] = (tb_vec3){1.5, -0.7, 2.0};
    s.pos[1] = (tb_vec3){1.0, 1.0, 9.4};   /* heads for z = L */
    s.vel[1] = (tb_vec3){-0.25, 0.1, 1.0};
    s.omega[1] = (tb_vec3){-1.0, 0.4, 0.3};
    tb_vec3 v0[2] = {s.vel[0], s.vel[1]}, w0[2] = {s.omega[0], s.omega[1]};
    CHECK(fixture_start(&s) == 0, "prepare");
    tb_error err;
    for (int k = 0; k < 1000; k++) CHECK(tb_verlet_step(&s, &err) == 0, "step: %s", err.msg);
    for (int p = 0; p < 2; p++) {
        CHECK(s.vel[p].x == v0[p].x && s.vel[p].y == v0[p].y,
              "particle %d: transverse velocity changed at a smooth plate", p);
        CHECK(s.omega[p].x == w0[p].x && s.omega[p].y == w0[p].y && s.omega[p].z == w0[p].z,
              "particle %d: spin changed at a smooth plate", p);
        CHECK(s.vel[p].z * v0[p].z < 0.0, "particle %d must rebound", p);
        /* against an infinite mass m_eff = m */
        double m = s.mass[p], beta = sc.gamma_n / (2 * m), wd = sqrt(sc.kn / m - beta * beta);
        CHECK_REL(-s.vel[p].z / v0[p].z, exp(-beta * M_PI / wd), 0.005);
    }
    tb_sim_free(&s);
    return check_report("test_end_plates");
}
