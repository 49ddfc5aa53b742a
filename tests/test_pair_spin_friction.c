/* Oblique collisions of unequal, spinning spheres against MODEL.md computed
 * a second time in the test (tests/model_ref.h: its own contact-point
 * velocity, Eq. 1, Eq. 2, caps, history and 0.1 reset, torques on i and j,
 * velocity Verlet). The engine runs its real stepping: the lane kernel that
 * every production scene with friction and history runs, the scalar pair
 * kernel (the tests-only switch sim.pairs_scalar, which test_pair_lanes
 * holds to the same bits), and the scalar kernel without history that a
 * scene with k_g = 0 selects; each with damping_velocity predicted (the
 * default) and half.
 *
 * Compared at every step: positions, velocities, spins, and the force and
 * torque on both spheres; after the collision the velocities and spins.
 * Tolerance 1e-11 of each quantity's scale (velocity 1, spin 1/a_j or the
 * largest initial spin, force k_n 0.01 d_ij, torque that times a_i): the two
 * computations are the same arithmetic in a different order, so they differ
 * by round-off only (measured: 1.3e-15 at worst over all runs), which grows
 * at most linearly over the ~35 steps of a contact, far below 1e-11; the
 * reference checks that no test of a discontinuity (touching or not,
 * |u| > 0.1) sits within 1e-9 of its threshold, where round-off could flip
 * it and the comparison would mean nothing. A wrong term changes the
 * trajectory at the order of the term: 1e-3 and more of the scale (the
 * planted errors below).
 *
 * Planted errors (tests/mutation/planted_errors.sh plants each in a copy of
 * the tree, in both kernels where the term lives, and runs this test): each
 * fails here, in every run it can touch, by the smallest deviation given
 * (units of the scale; tolerance 1e-11):
 *   (a) rolling term with the mean radius for both spheres   18/18 runs, >= 0.50
 *   (b) torque on j with the wrong sign                        18/18 runs, >= 0.64
 *   (c) a_i w_i - a_j w_j in place of a_i w_i + a_j w_j        18/18 runs, >= 0.093
 *   (d) u projected on the tangent plane at each step          16/18 runs, >= 1.0e-3
 *       (the two k_g = 0 runs keep no u)
 *   (f) no reset at |u| > 0.1                                   8/18 runs (those with a reset)
 * (counted over the 18 runs of the first five cases; the sixth case and the
 * friction_cap = sum runs came later and are not in these counts: ignoring
 * friction_cap in the engine fails 48 checks here, measured by hand)
 * The table with the other tests is in docs/accuracy.md "Planted errors". */
#include "pair_cases.h"

/* Runs case c through the engine (scalar: the scalar pair kernel) and the
 * reference side by side; returns the largest deviation over the run. */
static long sum_bound_total, sum_only_bound_total;   /* over the cap_sum runs */

static double run_case(const pair_case *c, int predicted, int scalar, int cap_sum)
{
    ref_sys S;
    case_system(&S, c, predicted);
    S.cap_sum = cap_sum;
    tb_scene sc = ref_scene(&S, c->gs, c->mu);
    tb_sim s;
    CHECK(ref_engine_sim(&s, &sc, &S, scalar) == 0, "%s: engine start", c->name);
    ref_start(&S);
    CHECK(S.pair_contact_steps == 0, "%s: must start apart", c->name);
    CHECK(c->kg > 0.0 ? s.has_history : (!s.has_history && s.has_transverse),
          "%s: the scene must select the kernel meant", c->name);

    double dij = 0.5 * (c->di + c->dj), ai = 0.5 * c->di;
    double wscale = fmax(1.0 / (0.5 * c->dj), fmax(rv_norm(c->wi), rv_norm(c->wj)));
    double fscale = S.kn * 0.01 * dij, tscale = fscale * ai;
    ref_dev worst = {0, 0, 0, 0, 0}, first = {0, 0, 0, 0, 0};
    long contact_end = -1, first_contact = -1;
    tb_error err;
    for (int k = 0; k < 5000; k++) {
        if (tb_verlet_step(&s, &err)) {
            CHECK(0, "%s: engine step %d failed: %s", c->name, k, err.msg);
            break;
        }
        long before = S.pair_contact_steps;
        ref_step(&S);
        ref_dev d = ref_compare(&s, &S, 1.0, wscale, fscale, tscale);
        ref_dev_max(&worst, d);
        if (S.pair_contact_steps > before && first_contact < 0) {
            first_contact = S.step;
            first = d;   /* the first step in contact: force and torque on both */
        }
        if (S.pair_contact_steps == before && S.pair_contact_steps > 0 && contact_end < 0)
            contact_end = S.step;
        if (contact_end >= 0 && S.step > contact_end + 10) break;
    }
    ref_dev end = ref_compare(&s, &S, 1.0, wscale, fscale, tscale);
    long contact = S.pair_contact_steps;
    printf("%-28s %s %s%s: %3ld contact steps (caps: damping %ld, spring %ld, sum %ld (%ld with each "
           "term below), free %ld; resets %ld), margin %.1e; deviation: first contact step f %.1e tau %.1e; "
           "worst pos %.1e vel %.1e spin %.1e f %.1e tau %.1e; worst %.1e\n",
           c->name, predicted ? "predicted" : "half     ",
           c->kg == 0.0 ? "scalar, no history" : scalar ? "scalar" : "lanes ", cap_sum ? ", cap sum" : "",
           contact, S.damping_bound, S.spring_bound, S.sum_bound, S.sum_only_bound, S.free_steps,
           S.resets_threshold, S.margin, first.force,
           first.torque, worst.pos, worst.vel, worst.spin, worst.force, worst.torque, ref_dev_worst(worst));
    printf("    after: v_i (%+.6f %+.6f %+.6f) w_i (%+.6f %+.6f %+.6f) w_j (%+.6f %+.6f %+.6f)\n",
           S.v[0].x, S.v[0].y, S.v[0].z, S.w[0].x, S.w[0].y, S.w[0].z, S.w[1].x, S.w[1].y, S.w[1].z);

    const double tol = 1e-11;
    CHECK(contact_end > 0, "%s: the collision must end", c->name);
    CHECK(S.margin > 1e-9, "%s: a discontinuity within %.1e of its threshold: ill-conditioned case",
          c->name, S.margin);
    CHECK(first.force <= tol && first.torque <= tol, "%s: first contact step: force %.3g torque %.3g",
          c->name, first.force, first.torque);
    CHECK(end.vel <= tol && end.spin <= tol, "%s: after the collision: velocity %.3g spin %.3g", c->name,
          end.vel, end.spin);
    CHECK(ref_dev_worst(worst) <= tol, "%s: deviation %.3g during the run", c->name, ref_dev_worst(worst));
    /* the case is what its name says */
    long bound = S.damping_bound > S.spring_bound ? S.damping_bound : S.spring_bound;
    if (cap_sum) bound = S.sum_bound;
    if (c->caps == 1) CHECK(2 * bound > contact, "%s: caps must bind (%ld of %ld)", c->name, bound, contact);
    if (c->caps == 0)
        CHECK(S.damping_bound + S.spring_bound + S.sum_bound <= 2, "%s: caps must not bind (%ld, %ld, %ld)",
              c->name, S.damping_bound, S.spring_bound, S.sum_bound);
    sum_bound_total += S.sum_bound;
    sum_only_bound_total += S.sum_only_bound;
    CHECK(S.resets_threshold >= c->resets, "%s: %ld resets at |u| > 0.1, expected >= %d", c->name,
          S.resets_threshold, c->resets);
    /* the spins must have changed by the friction at the order of themselves */
    double dw = rv_norm(rv_minus(S.w[1], c->wj));
    CHECK(dw > 0.05 * wscale, "%s: friction must act on the spins (%.3g)", c->name, dw);
    tb_sim_free(&s);
    return ref_dev_worst(worst);
}

int main(void)
{
    double ds = pow(2.0, 1.0 / 6.0), db = 2.0 * ds, dm = 1.3 * ds;
    const pair_case cases[] = {
        /* the paper's small-pair friction: both terms at the bound */
        {"b-s, caps bind, spins z", 2.0, 0.1, 500.0, db, ds - 0.15, 0.5, 0.3,
         {0.0, 0.0, 3.0}, {0.0, 0.0, -4.0}, 1, 0},
        /* mu large: Eq. 2 as it is, spins on unrelated axes */
        {"b-m, caps free, skew spins", 2.0, 50.0, 500.0, db - 0.1, dm, 0.6, 1.1,
         {1.5, -2.0, 0.5}, {-3.0, 1.0, 2.0}, 0, 0},
        /* the paper's big-pair friction, spins along the approach and across */
        {"b-s, mixed caps, spins x/y", 10.0, 0.5, 500.0, db, ds, 0.7, 2.0,
         {2.0, 0.0, 0.0}, {0.0, 5.0, 0.0}, -1, 0},
        /* fast spins: |u| passes 0.1 within the contact */
        {"m-s, reset in contact", 6.0, 0.3, 500.0, dm, ds - 0.2, 0.4, -0.7,
         {0.0, 3.0, 9.0}, {-2.0, 0.0, 14.0}, -1, 1},
        /* moderate friction: some steps where the two terms' sum passes
         * mu |f_n| while each stays below (where the cap readings differ) */
        {"b-m, sum over the cap", 10.0, 1.5, 500.0, db, dm, 0.6, 1.1,
         {1.5, -2.0, 0.5}, {-3.0, 1.0, 2.0}, -1, 0},
        /* k_g = 0: the scalar kernel without history, as the scene selects it */
        {"b-s, k_g = 0 (no history)", 10.0, 0.5, 0.0, db, ds - 0.1, 0.6, 0.9,
         {0.5, 2.5, -1.0}, {3.0, -2.0, 4.0}, -1, 0},
    };
    int ncases = (int)(sizeof cases / sizeof cases[0]);
    double worst = 0.0;
    for (int c = 0; c < ncases; c++)
        for (int predicted = 1; predicted >= 0; predicted--)
            for (int scalar = 0; scalar < 2; scalar++) {
                if (cases[c].kg == 0.0 && scalar) continue;   /* one kernel only */
                worst = fmax(worst, run_case(&cases[c], predicted, scalar, 0));
            }
    /* [contact] friction_cap = sum, the reading MODEL.md did not choose (its
     * sensitivity runs, docs/validation.md): the cases with a history, where
     * the two readings differ; the reference bounds the sum of its terms */
    for (int c = 0; c < ncases; c++)
        for (int predicted = 1; predicted >= 0; predicted--)
            for (int scalar = 0; scalar < 2; scalar++)
                if (cases[c].kg > 0.0) worst = fmax(worst, run_case(&cases[c], predicted, scalar, 1));
    CHECK(sum_only_bound_total > 0, "cap sum: no step where the sum binds and each term does not (%ld)",
          sum_only_bound_total);
    printf("largest deviation from the reference: %.2e (tolerance 1e-11)\n", worst);
    return check_report("test_pair_spin_friction");
}
