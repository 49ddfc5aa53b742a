/* ARKODE drops a curved-wall history where the contact ends (MODEL.md: u
 * resets "when the pair is no longer in contact"), inside its sampling
 * interval (planted error j of tests/mutation/planted_errors.sh). A sphere
 * dropped on the rough floor of a fast drum bounces twice, sliding through
 * each contact (the floor moves at omega R = 3 under it), so that it
 * leaves each contact holding a wall history u; its second flight (0.07
 * long) begins and ends between two samples of the coarse interval.
 * Checked, with the geometry computed here (rho + a > R), not the
 * engine's:
 * - whenever a sample finds the sphere apart from the wall, the stored
 *   history is exactly zero;
 * - some flight lies inside one coarse interval (the case where only the
 *   root at the contact's end can reset u before the next contact);
 * - the trajectory at t = 0.8 is the same whatever the interval (0.1, or
 *   0.00625: shorter than any flight, so that the interval-end check
 *   alone would reset u before the next contact) to the tolerance's level
 *   (measured: 1e-8): the history restarts from zero at the next contact
 *   either way. A history kept over the flight (its root not found) starts
 *   the next contact with -k_g u (capped at mu f_n): differences of 1e-5
 *   to 1e-3;
 * - the energy balance (wall work and the reset energy included) closes. */
#include "arkode.h"
#include "check.h"
#include "energy.h"
#include "scene_fixture.h"

#define R 3.0
#define MAXFLIGHTS 64

typedef struct outcome {
    tb_vec3 pos, vel, omega;
    double balance, umax;   /* largest |u| seen at a sample */
    int apart_nonzero;      /* samples apart from the wall with u != 0 */
    int nflights;
    double flight_start[MAXFLIGHTS], flight_end[MAXFLIGHTS];  /* bracketed by samples */
} outcome;

/* the test's own contact test with the curved wall */
static int touches_wall(tb_vec3 r, double d)
{
    return sqrt(r.x * r.x + r.y * r.y) + 0.5 * d > R;
}

static outcome bounce(double interval, int64_t steps)
{
    double d = pow(2.0, 1.0 / 6.0), g = 5.0;
    /* a fast drum and little friction: the floor slides under the sphere
     * at omega R = 3 through every contact, u grows to history_reset (and
     * resets, root-found) and leaves each contact at a random |u| */
    tb_scene sc = fixture_scene(4.0, 2.0 * R, 1.0, g, interval);
    fixture_friction(&sc, 2.0, 0.1);
    tb_sim s;
    outcome r;
    memset(&r, 0, sizeof r);
    CHECK(fixture_sim(&s, &sc, 1, d) == 0, "sim");
    /* 0.005 above the floor, falling at 0.3: the second flight (0.07 long)
     * then lies inside the coarse interval [0.4, 0.5] (any start from 0.004
     * to 0.007 does) */
    s.pos[0] = (tb_vec3){0.0, -(R - 0.5 * d - 0.005), 2.0};
    s.vel[0] = (tb_vec3){0.0, -0.3, 0.0};
    CHECK(fixture_start(&s) == 0, "start");
    tb_energy e0 = tb_energy_compute(&s);
    tb_arkode_opts o = {1e-9, 1e-12, -1};
    tb_arkode *a;
    tb_error err;
    CHECK(tb_arkode_create(&a, &s, &o, &err) == 0, "create: %s", err.msg);
    int was_touching = touches_wall(s.pos[0], d), in_flight = 0;
    double t_prev = 0.0;
    while (s.step < steps) {
        int rc = tb_arkode_step(a, &s, &err);
        CHECK(rc == 0, "step: %s", err.msg);
        if (rc) break;
        double t = (double)s.step * interval;
        tb_vec3 u = s.wall_u[0];
        double um = sqrt(v3_dot(u, u));
        if (um > r.umax) r.umax = um;
        int touching = touches_wall(s.pos[0], d);
        if (!touching && (u.x != 0.0 || u.y != 0.0 || u.z != 0.0)) r.apart_nonzero++;
        /* a flight seen by the samples: it began after t_prev's sample
         * (touching) and ended before t's (touching again), or spans apart
         * samples; its bracket [start, end] holds it */
        if (was_touching && !touching && r.nflights < MAXFLIGHTS) {
            r.flight_start[r.nflights] = t_prev;
            in_flight = 1;
        }
        if (in_flight && touching) {
            r.flight_end[r.nflights++] = t;
            in_flight = 0;
        }
        was_touching = touching;
        t_prev = t;
    }
    tb_energy e1 = tb_energy_compute(&s);
    r.pos = s.pos[0];
    r.vel = s.vel[0];
    r.omega = s.omega[0];
    r.balance = (tb_energy_total(e1) - tb_energy_total(e0) - s.work_wall + s.dissipated) /
                (s.mass[0] * g * 2.0 * R);
    printf("interval %.5f: %d flights seen, max |u| %.4g, x %.9f, y %.9f, vx %.9f, vy %.9f, "
           "spin %.9f, balance %.2e\n",
           interval, r.nflights, r.umax, r.pos.x, r.pos.y, r.vel.x, r.vel.y, r.omega.z, r.balance);
    tb_arkode_free(a);
    tb_sim_free(&s);
    return r;
}

int main(void)
{
    double coarse_dt = 0.1, fine_dt = 0.1 / 16.0;
    /* both to t = 0.8: two bounces, then sliding */
    outcome coarse = bounce(coarse_dt, 8), fine = bounce(fine_dt, 128);
    CHECK(fine.nflights >= 2, "the sphere must bounce (%d flights)", fine.nflights);
    CHECK(fine.umax > 1e-3, "the contacts must build a history (max |u| %g)", fine.umax);
    CHECK(coarse.apart_nonzero == 0 && fine.apart_nonzero == 0,
          "history kept apart from the wall at %d, %d samples", coarse.apart_nonzero,
          fine.apart_nonzero);
    /* a flight of the fine run inside one interval of the coarse one */
    int inside = 0;
    for (int f = 0; f < fine.nflights; f++) {
        double lo = fine.flight_start[f], hi = fine.flight_end[f];
        if (floor(lo / coarse_dt + 1e-9) == floor(hi / coarse_dt - 1e-9)) inside++;
    }
    CHECK(inside >= 1, "no flight inside a coarse interval (%d flights)", fine.nflights);
    printf("%d of %d flights inside one coarse interval\n", inside, fine.nflights);
    CHECK_ABS(coarse.pos.x, fine.pos.x, 1e-7);
    CHECK_ABS(coarse.pos.y, fine.pos.y, 1e-7);
    CHECK_ABS(coarse.vel.x, fine.vel.x, 1e-6);
    CHECK_ABS(coarse.vel.y, fine.vel.y, 1e-6);
    CHECK_ABS(coarse.omega.z, fine.omega.z, 1e-5);
    CHECK_ABS(coarse.balance, 0.0, 1e-7);
    CHECK_ABS(fine.balance, 0.0, 1e-7);
    return check_report("test_arkode_wall_leave");
}
