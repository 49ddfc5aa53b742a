/* The contact law, written once: MODEL.md's Eq. 1 (normal), Eq. 2
 * (transverse), the caps mu |f_n| on each of Eq. 2's terms (or on their sum,
 * [contact] friction_cap = sum: a sensitivity reading), and the contact
 * history u with its two resets (|u| > history_reset within a contact, and
 * separation). Every contact of the engine is evaluated here: particle
 * pairs through pair_contact.h (the force pass's scalar path and lane
 * kernel, and ARKODE's rates), the boundaries through wall.c's
 * tb_boundary_contact (Verlet's force pass and ARKODE's rates). The
 * geometry that feeds it (n, overlap, the velocity of the contact points)
 * is contact_geometry.h's.
 *
 * Inputs: n from the partner to the particle, the overlap delta, the
 * contact points' relative velocity twice: w, which advances u (at the half
 * step: the midpoint rule), and wd, the one the damping terms see ([run]
 * damping_velocity: the same w, or the full-step velocity predicted from
 * the last forces); vn = n . (the damping's relative velocity).
 *
 * Written without branches on the data (selects), so that the lane kernel
 * vectorises; a select gives the same bits as the branch it replaces. The
 * flags (transverse, history, advance) are constants at the hot call sites:
 * the compiler drops what a scene does not need. */
#ifndef TB_CONTACT_H
#define TB_CONTACT_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "scene.h"
#include "sim.h"
#include "vec3.h"

#define TB_INLINE static inline __attribute__((always_inline))

typedef struct tb_contact_params {
    double kn, gamma_n, kg;
    double reset2;      /* history_reset^2 */
    double dt;
    int cap_sum;        /* friction_cap = sum: Eq. 2 bounded as a whole (0: each term) */
} tb_contact_params;

/* The scene's [contact] values for a step of dt (0 for ARKODE's rates). */
static inline tb_contact_params tb_contact_params_of(const tb_scene *sc, double dt)
{
    tb_contact_params cp;
    cp.kn = sc->kn;
    cp.gamma_n = sc->gamma_n;
    cp.kg = sc->kg;
    cp.reset2 = sc->history_reset * sc->history_reset;
    cp.dt = dt;
    cp.cap_sum = sc->friction_cap_sum;
    return cp;
}

typedef struct tb_contact_result {
    tb_vec3 f;          /* force on the particle (minus on the partner) */
    tb_vec3 ft;         /* its transverse part (for the torques) */
    tb_vec3 vs;         /* v^s, the transverse part of w: du/dt */
    double diss;        /* energy the contact dissipates in this step (the
                           rate, for ARKODE): see tb_contact_law */
} tb_contact_result;

/* The caps: t scaled to magnitude cap (>= 0) when longer, else unchanged.
 * The scale is computed either way (0/0 when t = 0 = cap: not selected). */
TB_INLINE tb_vec3 tb_cap(tb_vec3 t, double cap)
{
    double t2 = v3_dot(t, t);
    double s = cap / sqrt(t2);
    int over = t2 > cap * cap;
    tb_vec3 ts = v3_scale(t, s);
    return v3(over ? ts.x : t.x, over ? ts.y : t.y, over ? ts.z : t.z);
}

/* The part of w in the tangent plane of n: v^s = w - (w . n) n. */
TB_INLINE tb_vec3 tb_tangential(tb_vec3 w, tb_vec3 n) { return v3_sub(w, v3_scale(n, v3_dot(w, n))); }

/* Energy in the normal spring, 1/2 k_n delta^2, and in the transverse one,
 * 1/2 k_g |u|^2. */
TB_INLINE double tb_normal_energy(double kn, double delta) { return 0.5 * kn * delta * delta; }
TB_INLINE double tb_history_energy(double kg, tb_vec3 u) { return 0.5 * kg * v3_dot(u, u); }

/* The torque of a contact's transverse force f_t on a particle of contact
 * radius a: f_t acts at -a n from the centre, tau = -a (n x f_t). For a
 * pair the same on i and on j (-f_t at +a_j n); nxft = n x f_t. */
TB_INLINE tb_vec3 tb_contact_torque(double a, tb_vec3 nxft) { return v3_scale(nxft, -a); }

/* Whether a history is held (u = 0 between contacts). */
TB_INLINE int tb_history_held(tb_vec3 u) { return u.x != 0.0 || u.y != 0.0 || u.z != 0.0; }

/* The same as bits, non-zero when held: some component's bits without the
 * sign are not zero (+-0 is not held, a NaN is, as above). For hot loops:
 * GCC turns the comparisons into branches, coin flips over a list. */
TB_INLINE uint64_t tb_history_held_bits(const tb_vec3 *u)
{
    uint64_t bx, by, bz;
    memcpy(&bx, &u->x, 8);
    memcpy(&by, &u->y, 8);
    memcpy(&bz, &u->z, 8);
    return (bx | by | bz) << 1;
}

/* The reset on separation (MODEL.md: u resets "when the pair is no longer in
 * contact"), the one for pairs, boundaries and ARKODE: u to zero, its spring
 * energy added to *diss (it is lost). Returns whether there was one. */
TB_INLINE int tb_history_separate(tb_vec3 *u, double kg, double *diss)
{
    if (!tb_history_held(*u)) return 0;
    *diss += tb_history_energy(kg, *u);
    *u = v3(0.0, 0.0, 0.0);
    return 1;
}

/* The reset within a contact: |u| > history_reset (0.1 in the paper), as
 * the sign of the margin history_reset^2 - |u|^2, which is also ARKODE's
 * root function for it (falling through zero where the reset happens). */
TB_INLINE double tb_history_margin(tb_vec3 u, double reset2) { return reset2 - v3_dot(u, u); }
TB_INLINE int tb_history_over(tb_vec3 u, double reset2) { return tb_history_margin(u, reset2) < 0.0; }

/* One contact. u: the history (read when history, and stepped when
 * advance). advance = 1: a Verlet step of length dt, in MODEL.md's order:
 * u += v^s dt, reset u if |u| > history_reset, then the force; the caps
 * never modify u. advance = 0 (ARKODE's rates): u is a state, the force is
 * evaluated at it as it is.
 *
 * diss, the energy balance's share of the contact: what it takes from the
 * particles, the power of its force on the relative motion of the contact
 * points, less what its transverse spring stores (the normal spring is
 * conservative: its energy is in the balance's E):
 *     D = gamma_n vn^2 - f_t . w - d/dt (1/2 k_g |u|^2)
 * (f_t . w, not f_t . v^s: u is a plain vector sum, so k_g u has a normal
 * part as n turns). advance = 0: that rate, with d/dt 1/2 k_g |u|^2 =
 * k_g u . v^s. advance = 1: over the step, the powers at the damping's
 * velocity wd times dt and the spring's change of energy exact, resets
 * included (a reset's spring energy is lost), so that the balance closes to
 * second order in dt (docs/accuracy.md). */
TB_INLINE tb_contact_result tb_contact_law(const tb_contact_params *cp, double gamma_s, double mu,
                                           tb_vec3 n, double delta, double vn, tb_vec3 w,
                                           tb_vec3 wd, tb_vec3 *u, int transverse, int history,
                                           int advance)
{
    tb_contact_result r;
    /* Eq. 1, unclamped: f_n = k_n (d_ij - r_ij) - gamma_n (n . v_ij); the
     * damping may make it slightly attractive ([choice], MODEL.md) */
    double fn = cp->kn * delta - cp->gamma_n * vn;
    double pn = cp->gamma_n * vn * vn;                   /* Eq. 1's damping power */
    r.f = v3_scale(n, fn);
    r.ft = v3(0.0, 0.0, 0.0);
    r.vs = v3(0.0, 0.0, 0.0);
    if (!transverse) {
        r.diss = advance ? pn * cp->dt : pn;
        return r;
    }

    /* Eq. 2: f_t = -gamma_s v^s - k_g u, each term capped at mu |f_n|
     * (MODEL.md's [choice]); cap_sum: the two terms' sum capped instead */
    tb_vec3 vs = tb_tangential(w, n);
    tb_vec3 vsd = tb_tangential(wd, n);
    r.vs = vs;
    double cap = mu * fabs(fn);
    tb_vec3 fd = v3_scale(vsd, -gamma_s);                 /* -gamma_s v^s */
    r.ft = cp->cap_sum ? fd : tb_cap(fd, cap);
    double de = 0.0;          /* the spring's energy: its rate, or its change */
    if (history) {
        tb_vec3 uu = *u;
        if (advance) {
            double e0 = tb_history_energy(cp->kg, uu);
            /* u = sum of v^s dt over the contact; reset past history_reset */
            uu = v3_add(uu, v3_scale(vs, cp->dt));
            int reset = tb_history_over(uu, cp->reset2);
            uu = v3(reset ? 0.0 : uu.x, reset ? 0.0 : uu.y, reset ? 0.0 : uu.z);
            *u = uu;
            de = tb_history_energy(cp->kg, uu) - e0;
        } else {
            de = cp->kg * v3_dot(uu, vs);
        }
        tb_vec3 fs = v3_scale(v3_scale(uu, cp->kg), -1.0);               /* -k_g u */
        r.ft = v3_add(r.ft, cp->cap_sum ? fs : tb_cap(fs, cap));
    }
    if (cp->cap_sum) r.ft = tb_cap(r.ft, cap);
    r.f = v3_add(r.f, r.ft);
    r.diss = advance ? (pn - v3_dot(r.ft, wd)) * cp->dt - de : pn - v3_dot(r.ft, w) - de;
    return r;
}

/* One step of a contact (the form the tests call): history when u is given. */
static inline tb_contact_result tb_contact_eval(const tb_contact_params *cp, double gamma_s,
                                                double mu, tb_vec3 n, double delta, double vn,
                                                tb_vec3 w, tb_vec3 wd, tb_vec3 *u, int transverse)
{
    return tb_contact_law(cp, gamma_s, mu, n, delta, vn, w, wd, u, transverse, u != NULL, 1);
}

#endif
