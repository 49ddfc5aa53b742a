/* The energy-residual guard (engine/physics/guard.c): a sphere at rest on the wall of
 * a still drum conserves its energy balance; kinetic energy put in by hand
 * between two checks is energy from nothing, and the next check reports it
 * as a residual of exactly that size (in units of N m g D), tripping the
 * guard when it exceeds TB_GUARD_RESIDUAL and not when it stays below.
 * An overlap beyond TB_BLOWUP_OVERLAP stops the step naming the particle
 * with the largest one (not the first beyond the limit). */
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "guard.h"
#include "scene_fixture.h"

/* Runs to the next energy check after injecting `inject` (units of m g D)
 * of upward kinetic energy at step 250; returns the step status. */
static int run_with_injection(double inject, tb_error *err, int64_t *step)
{
    const double R = 5.0, g = 5.0, dt = 0.001;
    tb_scene sc = fixture_scene(4.0, 2.0 * R, 0.0, g, dt);
    tb_sim s;
    fixture_sim(&s, &sc, 1, 1.0);   /* m = 1 */
    s.pos[0] = (tb_vec3){0.0, -(R - 0.5 + g / sc.kn), 2.0};   /* at its equilibrium overlap */
    CHECK(fixture_start(&s) == 0, "prepare");
    int rc = TB_OK;
    for (int k = 0; k < 2000 && rc == TB_OK; k++) {
        if (s.step == 250 && inject > 0.0) {
            double scale = 1.0 * g * 2.0 * R;   /* N m g D */
            s.vel[0].y += sqrt(2.0 * inject * scale);   /* from rest: 1/2 m v^2 = inject scale */
        }
        rc = tb_verlet_step(&s, err);
        if (inject > 0.0 && s.step == 300) break;
    }
    *step = s.step;
    tb_sim_free(&s);
    return rc;
}

/* Eight spheres on the axis of a still drum, 2 apart; pairs (1, 2) and
 * (5, 6) pressed together to overlaps of 0.92 and 0.96 of a diameter
 * (both beyond the limit; a pair's overlap counts at its lower id). */
static void overlap_report(void)
{
    tb_scene sc = fixture_scene(20.0, 10.0, 0.0, 0.0, 0.0005);
    tb_sim s;
    tb_error err;
    CHECK(fixture_sim(&s, &sc, 8, 1.0) == 0, "sim");
    for (int p = 0; p < 8; p++) s.pos[p] = (tb_vec3){0.0, 0.0, 2.0 + 2.0 * p};
    s.pos[2].z = s.pos[1].z + (1.0 - 0.92);
    s.pos[6].z = s.pos[5].z + (1.0 - 0.96);
    CHECK(fixture_start(&s) == 0, "prepare");
    int rc = tb_verlet_step(&s, &err);
    CHECK(rc == TB_EBLOWUP, "an overlap of 0.96 d must stop the step (status %d)", rc);
    CHECK(strstr(err.msg, "overlap 0.9") != NULL, "quantity: %s", err.msg);
    CHECK(strstr(err.msg, "particle id 5 ") != NULL, "the largest overlap is at id 5: %s", err.msg);
    printf("%s\n", err.msg);
    tb_sim_free(&s);
}

int main(void)
{
    overlap_report();
    tb_error err;
    int64_t step;
    int rc = run_with_injection(0.0, &err, &step);
    CHECK(rc == TB_OK && step == 2000, "at rest the guard must stay quiet: %s", rc ? err.msg : "");

    rc = run_with_injection(0.5 * TB_GUARD_RESIDUAL, &err, &step);
    CHECK(rc == TB_OK, "half the limit must pass: %s", rc ? err.msg : "");

    rc = run_with_injection(2.0 * TB_GUARD_RESIDUAL, &err, &step);
    CHECK(rc == TB_EBLOWUP && step == 300, "twice the limit must trip at the next check (step %lld)",
          (long long)step);
    const char *at = strstr(err.msg, "energy residual ");
    double residual = 0.0;
    CHECK(at && sscanf(at, "energy residual %lf", &residual) == 1, "no residual in: %s", err.msg);
    CHECK_REL(residual, 2.0 * TB_GUARD_RESIDUAL, 1e-2);
    CHECK(strstr(err.msg, "blow-up at step 300") != NULL, "step: %s", err.msg);
    CHECK(strstr(err.msg, "particle id 0") != NULL, "particle: %s", err.msg);
    printf("%s\n", err.msg);
    return check_report("test_guard");
}
