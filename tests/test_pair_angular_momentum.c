/* Angular momentum about the centre of mass (orbital + spin) through an
 * oblique collision of unequal, spinning spheres, run by the engine.
 *
 * What the model allows: MODEL.md's transverse force f_t acts on i at
 * -a_i n from its centre and on j at +a_j n from its centre; while the spheres
 * overlap by delta these two points are delta apart, so the pair's torque
 * about any point is r_ij x f_t - (a_i + a_j) n x f_t = -delta n x f_t (the
 * normal force is central and does not count). Hence
 *     dL/dt = -delta n x f_t = delta tau_i / a_i      (tau_i = -a_i n x f_t),
 *     |Delta L| <= B = integral of delta |f_t| dt <= 2 mu max(delta) J_n,
 * J_n the normal impulse: L is conserved to first order in the overlap
 * delta / d, not exactly. Velocity Verlet adds nothing to that: a kick
 * with central pair forces and a drift each keep sum m (r - c) x (v - V)
 * exactly, and uniform gravity moves neither r - c nor v - V; so the
 * engine's Delta L must equal the sum over steps of dt delta_k tau_i,k / a_i
 * (the forces of step k kick twice by dt/2 at the same positions) up to
 * round-off, and stay within B. Tolerance: 1e-12 |L| for the identity
 * (round-off of sums over ~40 steps of terms of size |L|, measured ~1e-15);
 * the wrong sign of the torque on j breaks it by 2 a_j B / a_i, of the
 * order of B itself (printed, ~1e-2 |L|).
 *
 * The same change, computed by the independent reference (tests/model_ref.h)
 * from its own forces, must agree to 1e-11 |L| as well. */
#include "pair_cases.h"

static rv L_about_cm(const tb_sim *s)
{
    double m[2], I[2];
    rv r[2], v[2], w[2];
    for (int p = 0; p < 2; p++) {
        m[p] = s->mass[p];
        I[p] = 1.0 / s->inv_inertia[p];
        r[p] = ref_from(s->pos[p]);
        v[p] = ref_from(s->vel[p]);
        w[p] = ref_from(s->omega[p]);
    }
    return ref_angular_momentum(m, I, r, v, w, 2);
}

static void run(const pair_case *c, double g)
{
    ref_sys S;
    case_system(&S, c, 1);
    S.g = g;
    tb_scene sc = ref_scene(&S, c->gs, c->mu);
    tb_sim s;
    CHECK(ref_engine_sim(&s, &sc, &S, 0) == 0, "%s: engine start", c->name);
    /* the masses the engine uses are MODEL.md's (the L below relies on them) */
    for (int p = 0; p < 2; p++) {
        CHECK_REL(s.mass[p], S.m[p], 1e-15);
        CHECK_REL(1.0 / s.inv_inertia[p], S.I[p], 1e-14);
    }
    ref_start(&S);
    rv L0 = L_about_cm(&s);
    double ai = 0.5 * c->di, dij = 0.5 * (c->di + c->dj);
    rv predicted = rv_make(0.0, 0.0, 0.0);
    double B = 0.0, Jn = 0.0, dmax = 0.0;
    int touched = 0;
    tb_error err;
    for (int k = 0; k < 2000; k++) {
        if (tb_verlet_step(&s, &err)) {
            CHECK(0, "%s: step %d: %s", c->name, k, err.msg);
            break;
        }
        ref_step(&S);
        rv rij = rv_minus(ref_from(s.pos[0]), ref_from(s.pos[1]));
        double dist = rv_norm(rij), delta = dij - dist;
        if (delta > 0.0) {
            touched = 1;
            rv tau = ref_from(s.torque[0]);
            predicted = rv_plus(predicted, rv_times(s.dt * delta / ai, tau));
            B += s.dt * delta * rv_norm(tau) / ai;
            /* the normal impulse, for the size of the bound (printed only:
             * f . n also holds the normal part of -k_g u) */
            rv f = rv_plus(ref_from(s.force[0]), rv_make(0.0, s.mass[0] * g, 0.0));
            Jn += s.dt * fabs(rv_dot(f, rv_times(1.0 / dist, rij)));
            dmax = fmax(dmax, delta);
        } else if (touched && dist > dij + 0.05) {
            break;
        }
    }
    rv L1 = L_about_cm(&s);
    rv dL = rv_minus(L1, L0);
    double Ls = rv_norm(L0);
    double identity = rv_norm(rv_minus(dL, predicted)) / Ls;
    double vs_ref = rv_norm(rv_plus(dL, S.lost_L)) / Ls;
    printf("%-28s g %.0f: |L| %.6f, |dL| %.3e (%.2e |L|), B %.3e, 2 mu max(delta) J_n %.3e; "
           "dL - sum dt delta tau_i/a_i: %.1e |L|; dL + reference's loss: %.1e |L|\n",
           c->name, g, Ls, rv_norm(dL), rv_norm(dL) / Ls, B, 2.0 * c->mu * dmax * Jn, identity, vs_ref);
    CHECK(touched, "%s: no contact", c->name);
    CHECK(identity <= 1e-12, "%s: Delta L differs from the model's torque defect by %.3g |L|", c->name,
          identity);
    CHECK(rv_norm(dL) <= B * (1.0 + 1e-9) + 1e-12 * Ls, "%s: |Delta L| %.6g above the bound %.6g",
          c->name, rv_norm(dL), B);
    CHECK(vs_ref <= 1e-11, "%s: Delta L against the reference: %.3g |L|", c->name, vs_ref);
    /* the test means something only if friction moved L between orbit and
     * spins by much more than the model's defect (measured: 50 to 100 times) */
    rv spin0 = rv_plus(rv_times(S.I[0], c->wi), rv_times(S.I[1], c->wj));
    rv spin1 = rv_plus(rv_times(S.I[0], ref_from(s.omega[0])), rv_times(S.I[1], ref_from(s.omega[1])));
    double moved = rv_norm(rv_minus(spin1, spin0)) / Ls;
    CHECK(moved > 10.0 * rv_norm(dL) / Ls, "%s: spin angular momentum moved by only %.3g |L|", c->name,
          moved);
    tb_sim_free(&s);
}

int main(void)
{
    double ds = pow(2.0, 1.0 / 6.0), db = 2.0 * ds, dm = 1.3 * ds;
    const pair_case cases[] = {
        {"b-s, caps bind, spins z", 2.0, 0.1, 500.0, db, ds - 0.15, 0.5, 0.3,
         {0.0, 0.0, 3.0}, {0.0, 0.0, -4.0}, 1, 0},
        {"b-m, caps free, skew spins", 2.0, 50.0, 500.0, db - 0.1, dm, 0.6, 1.1,
         {1.5, -2.0, 0.5}, {-3.0, 1.0, 2.0}, 0, 0},
        {"m-s, reset in contact", 6.0, 0.3, 500.0, dm, ds - 0.2, 0.4, -0.7,
         {0.0, 3.0, 9.0}, {-2.0, 0.0, 14.0}, -1, 1},
    };
    for (int c = 0; c < 3; c++) {
        run(&cases[c], 0.0);
        run(&cases[c], 5.0);
    }
    return check_report("test_pair_angular_momentum");
}
