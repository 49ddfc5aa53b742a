/* ARKODE locates each history reset (|u| reaching history_reset) inside its
 * sampling interval: a sphere dragged along the rough floor of a fast drum
 * slides, and its wall history resets every ~0.03 time units. The state after
 * 0.6 time units is then the same whatever the interval (t_c/5 or t_c/40) to
 * the tolerance's level (an interval-end reset would be late by up to a whole
 * interval: differences of order 1e-3), and the energy balance, wall work and
 * reset energy included, closes to the tolerance. */
#include "arkode.h"
#include "check.h"
#include "energy.h"
#include "scene_fixture.h"

typedef struct outcome { tb_vec3 pos, vel, omega; double balance; long roots; } outcome;

static outcome drag(double interval, int64_t steps)
{
    double d = pow(2.0, 1.0 / 6.0), m = d * d * d, R = 3.0;
    tb_scene sc = fixture_scene(4.0, 2.0 * R, 1.0, 5.0, interval);
    fixture_friction(&sc, 2.0, 0.1);
    tb_sim s;
    fixture_sim(&s, &sc, 1, d);
    /* resting on the floor at its static overlap m g / k_n */
    s.pos[0] = (tb_vec3){0.0, -(R - 0.5 * d + m * 5.0 / 1000.0), 2.0};
    fixture_start(&s);
    /* Verlet's first force pass stepped u by v^s dt and counted its
     * dissipation: start from u = 0 and empty accumulators */
    s.wall_u[0] = (tb_vec3){0.0, 0.0, 0.0};
    s.dissipated = s.work_wall = 0.0;
    tb_energy e0 = tb_energy_compute(&s);
    tb_arkode_opts o = {1e-9, 1e-12, -1};
    tb_arkode *a;
    tb_error err;
    outcome r = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0, 0};
    CHECK(tb_arkode_create(&a, &s, &o, &err) == 0, "create: %s", err.msg);
    while (s.step < steps) {
        int rc = tb_arkode_step(a, &s, &err);
        CHECK(rc == 0, "step: %s", err.msg);
        if (rc) break;
    }
    tb_arkode_stats st;
    tb_arkode_get_stats(a, &st);
    tb_energy e1 = tb_energy_compute(&s);
    double de = (e1.kinetic + e1.rotational + e1.potential + e1.elastic) -
                (e0.kinetic + e0.rotational + e0.potential + e0.elastic);
    r.pos = s.pos[0];
    r.vel = s.vel[0];
    r.omega = s.omega[0];
    r.balance = (de - s.work_wall + s.dissipated) / (m * 5.0 * 2.0 * R);
    r.roots = st.root_resets;
    printf("interval %.5f: %ld resets located, x %.9f, vx %.9f, spin %.9f, balance %.2e, %ld rhs\n",
           interval, r.roots, r.pos.x, r.vel.x, r.omega.z, r.balance, st.rhs_evals);
    tb_arkode_free(a);
    tb_sim_free(&s);
    return r;
}

int main(void)
{
    double tc = 0.0627;   /* the paper's lightest pair */
    /* both to t = 48 t_c/5 = 0.602 */
    outcome coarse = drag(tc / 5.0, 48), fine = drag(tc / 40.0, 384);
    CHECK(coarse.roots >= 10 && fine.roots >= 10, "resets located: %ld, %ld", coarse.roots, fine.roots);
    CHECK(fine.vel.x > 0.05, "the sphere must be dragged along (vx %g)", fine.vel.x);
    CHECK_ABS(coarse.pos.x, fine.pos.x, 1e-7);
    CHECK_ABS(coarse.pos.y, fine.pos.y, 1e-7);
    CHECK_ABS(coarse.vel.x, fine.vel.x, 1e-6);
    CHECK_ABS(coarse.vel.y, fine.vel.y, 1e-6);
    CHECK_ABS(coarse.omega.z, fine.omega.z, 1e-5);
    CHECK_ABS(coarse.balance, 0.0, 1e-7);
    CHECK_ABS(fine.balance, 0.0, 1e-7);
    return check_report("test_arkode_resets");
}
