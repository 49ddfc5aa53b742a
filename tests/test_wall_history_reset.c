/* The boundary histories of MODEL.md "Container" against the independent
 * reference (tests/model_ref.h): a spinning sphere bouncing on the rough
 * curved wall of a turning drum, and between two end plates, rough
 * (co-rotating, the scene's end_plates = rough) and smooth (MODEL.md: Eq. 1
 * only, no history, no torque). In each contact the history u grows by
 * v^s dt, resets to zero when |u| > 0.1, and is dropped when the sphere
 * leaves the boundary; the run goes through several of each (counted by the
 * reference and required), and the engine's trajectory and its stored
 * histories (sim.wall_u, sim.plate_u: checkpointed state) must follow the
 * reference step by step; and the rough wall and plates with [contact]
 * friction_cap = sum, the reference bounding the sum of Eq. 2's terms.
 *
 * Tolerance 1e-10 of each quantity's scale, for the reasons given in
 * test_pair_spin_friction.c: the same arithmetic in another order, round-off
 * only; the runs here are longer (1500 steps, a dozen contacts, each start
 * and end of contact a jump of the damping forces that passes round-off on),
 * measured 1.4e-12 at worst (the force on the wall, relative to k_n 0.01 d).
 * A missed reset leaves a history of up to 0.1, a spring force up to
 * k_g 0.1 = 50 (or its cap): 1e-2 of the scale and more. */
#include "ref_engine.h"

typedef struct wall_case {
    const char *name;
    double R, L, Omega, g;
    int plates_rough;
    double d;
    rv r, v, w;
    long steps;
    /* what the run must go through (reference counts) */
    int wall_thr, wall_sep, plate_thr, plate_sep, plate_contacts;
} wall_case;

static void run(const wall_case *c, int predicted, int cap_sum)
{
    ref_sys S;
    memset(&S, 0, sizeof S);
    S.cap_sum = cap_sum;   /* [contact] friction_cap = sum: the reference bounds the sum */
    S.kn = 1000.0;
    S.gamma_n = 5.0;
    S.kg = 500.0;
    S.reset = 0.1;
    S.R = c->R;
    S.L = c->L;
    S.Omega = c->Omega;
    S.g = c->g;
    S.wall_rough = 1;
    S.plates_rough = c->plates_rough;
    S.predicted = predicted;
    S.gamma_s[0][0] = 6.0;
    S.mu[0][0] = 0.3;
    S.n = 1;
    ref_set_particle(&S, 0, c->d, c->r, c->v, c->w);
    S.dt = M_PI / sqrt(S.kn / S.m[0]) / 35.0;   /* t_c / 35 against the wall */
    tb_scene sc = ref_scene(&S, 6.0, 0.3);
    tb_sim s;
    CHECK(ref_engine_sim(&s, &sc, &S, 0) == 0, "%s: engine start", c->name);
    CHECK(s.wall_u != NULL, "%s: a rough wall keeps a history", c->name);
    CHECK((s.plate_u[0] != NULL) == (c->plates_rough != 0), "%s: plate histories kept iff rough", c->name);
    ref_start(&S);

    double vs = rv_norm(c->v), ws = fmax(rv_norm(c->w), 2.0 / c->d);
    double fs = S.kn * 0.01 * c->d, ts = fs * 0.5 * c->d;
    ref_dev worst = {0, 0, 0, 0, 0};
    double worst_u = 0.0;
    long sep_seen = 0, sep_zero = 0;
    tb_error err;
    for (long k = 0; k < c->steps; k++) {
        if (tb_verlet_step(&s, &err)) {
            CHECK(0, "%s: step %ld: %s", c->name, k, err.msg);
            break;
        }
        long seps = S.wall_resets_separation + S.plate_resets_separation;
        ref_step(&S);
        ref_dev_max(&worst, ref_compare(&s, &S, vs, ws, fs, ts));
        /* the histories, relative to the reset threshold */
        worst_u = fmax(worst_u, ref_dist(s.wall_u[0], S.uwall[0]) / S.reset);
        for (int side = 0; side < 2; side++)
            if (s.plate_u[side])
                worst_u = fmax(worst_u, ref_dist(s.plate_u[side][0], S.uplate[side][0]) / S.reset);
        if (S.wall_resets_separation + S.plate_resets_separation > seps) {
            /* a separation dropped a history in the reference: the engine's
             * must be exactly zero (no round-off in a reset) */
            sep_seen++;
            int zero = s.wall_u[0].x == 0.0 && s.wall_u[0].y == 0.0 && s.wall_u[0].z == 0.0;
            for (int side = 0; side < 2; side++)
                if (s.plate_u[side])
                    zero = zero && s.plate_u[side][0].x == 0.0 && s.plate_u[side][0].y == 0.0 &&
                           s.plate_u[side][0].z == 0.0;
            sep_zero += zero;
        }
    }
    printf("%-30s %s: wall %ld contact steps (resets: %ld at |u| > 0.1, %ld on separation), plates %ld "
           "(%ld, %ld), margin %.1e; deviation pos %.1e vel %.1e spin %.1e f %.1e tau %.1e u %.1e; "
           "worst %.1e\n",
           c->name, predicted ? (cap_sum ? "predicted, cap sum" : "predicted") : "half     ", S.wall_contact_steps, S.wall_resets_threshold,
           S.wall_resets_separation, S.plate_contact_steps, S.plate_resets_threshold,
           S.plate_resets_separation, S.margin, worst.pos, worst.vel, worst.spin, worst.force, worst.torque,
           worst_u, fmax(ref_dev_worst(worst), worst_u));
    const double tol = 1e-10;
    CHECK(S.margin > 1e-9, "%s: a discontinuity within %.1e of its threshold: ill-conditioned", c->name,
          S.margin);
    CHECK(ref_dev_worst(worst) <= tol, "%s: trajectory deviates by %.3g", c->name, ref_dev_worst(worst));
    CHECK(worst_u <= tol, "%s: history deviates by %.3g of 0.1", c->name, worst_u);
    if (cap_sum) {
        /* another trajectory: what the case is for (its resets, a separation
         * from one boundary while touching no other) is the each-term run's;
         * here the sum must have been bounded */
        CHECK(S.sum_bound > 0, "%s, cap sum: the sum never reached mu |f_n|", c->name);
        tb_sim_free(&s);
        return;
    }
    CHECK(sep_zero == sep_seen, "%s: %ld of %ld separations left a non-zero history", c->name,
          sep_seen - sep_zero, sep_seen);
    CHECK(S.wall_resets_threshold >= c->wall_thr && S.wall_resets_separation >= c->wall_sep &&
              S.plate_resets_threshold >= c->plate_thr && S.plate_resets_separation >= c->plate_sep &&
              S.plate_contact_steps >= c->plate_contacts,
          "%s: the run must go through the resets it is for", c->name);
    if (!c->plates_rough && S.wall_contact_steps == 0) {
        /* smooth plates: no torque, the spin never changes */
        CHECK(s.omega[0].x == c->w.x && s.omega[0].y == c->w.y && s.omega[0].z == c->w.z,
              "%s: a smooth plate changed the spin", c->name);
    }
    tb_sim_free(&s);
}

int main(void)
{
    const wall_case cases[] = {
        /* dropped onto the bottom of a turning drum, spinning: slides with
         * resets in each contact, bounces (separations) and settles */
        {"rough wall, turning drum", 5.0, 20.0, 0.5, 5.0, 0, 1.5,
         {0.4, -4.2, 10.0}, {0.3, -3.0, 0.2}, {2.0, -3.0, 15.0}, 1500, 3, 2, 0, 0, 0},
        /* between rough co-rotating plates 4 apart, off the axis, no gravity */
        {"rough plates, turning drum", 5.0, 4.0, 0.5, 0.0, 1, 1.5,
         {2.0, 1.0, 1.2}, {0.2, -0.1, -1.3}, {-1.0, 4.0, 3.0}, 1500, 0, 0, 3, 3, 20},
        /* the same with MODEL.md's smooth plates: Eq. 1 only */
        {"smooth plates, turning drum", 5.0, 4.0, 0.5, 0.0, 0, 1.5,
         {2.0, 1.0, 1.2}, {0.2, -0.1, -1.3}, {-1.0, 4.0, 3.0}, 1500, 0, 0, 0, 0, 20},
    };
    for (int c = 0; c < 3; c++)
        for (int predicted = 1; predicted >= 0; predicted--) run(&cases[c], predicted, 0);
    /* the other cap reading at the rough wall and plates (wall.c's contacts
     * go through the same law) */
    for (int c = 0; c < 2; c++) run(&cases[c], 1, 1);
    return check_report("test_wall_history_reset");
}
