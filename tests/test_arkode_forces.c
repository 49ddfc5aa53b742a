/* ARKODE's right-hand side and Verlet's force pass see one physics: on a
 * cluster pressed into the rough curved wall and both rough end plates, with
 * spins, sliding and histories of every kind, the force and torque on every
 * particle agree to rounding. (Verlet's pass is run with dt = 0, so that it
 * does not step the histories before using them.) */
#include "arkode.h"
#include "check.h"
#include "forces.h"
#include "scene_fixture.h"
#include "vec3.h"

int main(void)
{
    double d = pow(2.0, 1.0 / 6.0);
    tb_scene sc = fixture_scene(4.0, 6.0, 0.3, 5.0, 0.001);
    sc.end_plates_rough = 1;
    fixture_friction(&sc, 2.0, 0.4);
    tb_sim s;
    CHECK(fixture_sim(&s, &sc, 6, d) == 0, "fixture");
    /* a short column in the drum's bottom, overlapping the wall, each other
     * and both plates (L = 4 < 2 d + overlaps) */
    for (int p = 0; p < 6; p++) {
        double dp = s.diameter[p] = s.dcontact[p] = d - 0.03 * p;
        s.pos[p] = (tb_vec3){0.35 * (p % 3) - 0.3, -3.0 + 0.5 * dp - 0.05 + 0.9 * (p / 3),
                             p % 2 ? 4.0 - 0.5 * dp + 0.04 : 0.5 * dp - 0.03};
        s.vel[p] = (tb_vec3){0.3 - 0.1 * p, 0.05 * p, 0.2 * (p % 2) - 0.1};
        s.omega[p] = (tb_vec3){0.5 * p - 1.0, 0.7, -0.4 * p};
    }
    tb_sim_set_masses(&s);
    CHECK(fixture_start(&s) == 0, "start");
    /* histories that are far from zero but below the reset */
    for (int64_t k = 0; k < s.pairs.n; k++) s.pairs.u[k] = (tb_vec3){0.01 * (double)k, -0.02, 0.015};
    for (int p = 0; p < 6; p++) {
        s.wall_u[p] = (tb_vec3){0.01, 0.02 * p / 6.0, -0.03};
        s.plate_u[0][p] = (tb_vec3){-0.02, 0.01, 0.0};
        s.plate_u[1][p] = (tb_vec3){0.015, -0.01, 0.0};
    }
    int contacts = 0;
    for (int64_t k = 0; k < s.pairs.n; k++) {
        tb_vec3 r = v3_sub(s.pos[s.pairs.i[k]], s.pos[s.pairs.j[k]]);
        if (sqrt(v3_dot(r, r)) < 0.5 * (s.dcontact[s.pairs.i[k]] + s.dcontact[s.pairs.j[k]])) contacts++;
    }
    CHECK(contacts >= 3, "the cluster must have pair contacts (has %d)", contacts);

    s.dt = 0.0;
    tb_forces_compute(&s);
    tb_vec3 fv[6], tv[6];
    for (int p = 0; p < 6; p++) { fv[p] = s.force[p]; tv[p] = s.torque[p]; }
    tb_error err;
    CHECK(tb_arkode_forces(&s, &err) == 0, "arkode forces: %s", err.msg);
    double scale = 0.0;
    for (int p = 0; p < 6; p++) scale = fmax(scale, sqrt(v3_dot(fv[p], fv[p])));
    CHECK(scale > 10.0, "the test needs real contact forces (largest %g)", scale);
    for (int p = 0; p < 6; p++) {
        tb_vec3 df = v3_sub(s.force[p], fv[p]), dq = v3_sub(s.torque[p], tv[p]);
        CHECK_ABS(sqrt(v3_dot(df, df)), 0.0, 1e-12 * scale);
        CHECK_ABS(sqrt(v3_dot(dq, dq)), 0.0, 1e-12 * scale);
    }
    /* the plates and the wall must really be touched */
    int wall = 0, plate = 0;
    for (int p = 0; p < 6; p++) {
        double rho = hypot(s.pos[p].x, s.pos[p].y);
        if (rho + 0.5 * s.dcontact[p] > 3.0) wall++;
        if (s.pos[p].z < 0.5 * s.dcontact[p] || s.pos[p].z > 4.0 - 0.5 * s.dcontact[p]) plate++;
    }
    CHECK(wall >= 3 && plate == 6, "wall contacts %d, plate contacts %d", wall, plate);
    tb_sim_free(&s);
    return check_report("test_arkode_forces");
}
