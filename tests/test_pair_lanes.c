/* The lane pair kernel (engine/physics/pair_lanes.c, vectorised) against the scalar
 * one (forces.c): the demo scene, both damping-velocity variants, advanced
 * through the lattice collapse and into the flowing bed, must give the same
 * bits in every position, velocity, spin, force and history. The lane
 * kernel in use is the widest this CPU has (AVX-512, AVX2 or SSE2). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fill.h"
#include "scene.h"
#include "sim.h"
#include "state_hash.h"
#include "verlet.h"

static void run(const tb_scene *sc, int scalar, int64_t steps, tb_sim *s)
{
    tb_error err;
    CHECK(tb_fill(s, sc, &err) == 0, "fill: %s", err.msg);
    s->pairs_scalar = scalar;
    CHECK(tb_verlet_prepare(s, &err) == 0, "prepare: %s", err.msg);
    tb_verlet_initial_forces(s);
    for (int64_t k = 0; k < steps; k++)
        if (tb_verlet_step(s, &err) != 0) {
            CHECK(0, "step %lld: %s", (long long)k, err.msg);
            return;
        }
}

static int same(const void *a, const void *b, size_t n) { return memcmp(a, b, n) == 0; }

int main(void)
{
    const char *src = getenv("SRC");
    char path[4096];
    snprintf(path, sizeof path, "%s/runs/demo.scene", src ? src : ".");
    tb_scene sc;
    tb_error err;
    if (tb_scene_load(path, &sc, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    for (int pred = 0; pred < 2; pred++) {
        sc.damping_predicted = pred;
        tb_sim a, b;
        run(&sc, 0, 2500, &a);
        run(&sc, 1, 2500, &b);
        size_t v = (size_t)a.n * sizeof(tb_vec3);
        CHECK(a.pairs.n > 0 && a.has_history, "the demo must have pairs with history");
        CHECK(same(a.pos, b.pos, v) && same(a.vel, b.vel, v) && same(a.omega, b.omega, v),
              "damping %s: lane and scalar kernels differ in the state", pred ? "predicted" : "half");
        CHECK(same(a.force, b.force, v) && same(a.torque, b.torque, v),
              "damping %s: lane and scalar kernels differ in the forces", pred ? "predicted" : "half");
        CHECK(a.pairs.n == b.pairs.n && same(a.pairs.u, b.pairs.u, (size_t)a.pairs.n * sizeof(tb_vec3)),
              "damping %s: histories differ", pred ? "predicted" : "half");
        CHECK(a.dissipated == b.dissipated, "dissipation differs: %.17g vs %.17g", a.dissipated,
              b.dissipated);
        int64_t touching = 0;
        for (int64_t k = 0; k < a.pairs.n; k++) touching += a.pairs.contact[k] == TB_TOUCH;
        CHECK(touching > a.n / 2, "too few contacts (%lld) to test anything", (long long)touching);
        char ha[33], hb[33];
        tb_state_hash(&a, ha);
        tb_state_hash(&b, hb);
        printf("damping %s: %lld pairs, %lld touching, state %s / %s\n", pred ? "predicted" : "half",
               (long long)a.pairs.n, (long long)touching, ha, hb);
        tb_sim_free(&a);
        tb_sim_free(&b);
    }
    return check_report("test_pair_lanes");
}
