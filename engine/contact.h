/* One contact: the paper's Eq. 1 (normal) and Eq. 2 (transverse) with the
 * history u and its resets, shared by particle pairs and the walls. The
 * caller supplies the geometry (n from partner to particle, overlap delta),
 * and the relative velocity of the contact points (rotation included) twice:
 * w at the half step, which advances the history u (the midpoint rule), and
 * wd, the one that enters the damping terms ([run] damping_velocity: the
 * same half-step velocity, or the full-step velocity predicted from the last
 * forces); vn = n . wd. */
#ifndef TB_CONTACT_H
#define TB_CONTACT_H

#include <math.h>
#include <stddef.h>

#include "vec3.h"

typedef struct tb_contact_params {
    double kn, gamma_n, kg;
    double reset2;      /* history_reset^2 */
    double dt;
} tb_contact_params;

typedef struct tb_contact_result {
    tb_vec3 f;          /* force on the particle (minus on the partner) */
    tb_vec3 ft;         /* its transverse part (for the torques) */
    double diss;        /* energy dissipated in this step (>= 0 but for the
                           capped spring's sliding term, which can return) */
} tb_contact_result;

/* Caps the magnitude of t at cap (>= 0); t unchanged when within it. */
static inline tb_vec3 tb_cap(tb_vec3 t, double cap)
{
    double t2 = v3_dot(t, t);
    if (t2 > cap * cap) {
        double s = cap / sqrt(t2);
        return v3_scale(t, s);
    }
    return t;
}

/* transverse: evaluate Eq. 2; u: the history (NULL when k_g u is not kept).
 * Order within a step (MODEL.md): u += v^s dt, reset if |u| > 0.1, then the
 * force; the caps never modify u. */
static inline __attribute__((always_inline)) tb_contact_result tb_contact_eval(const tb_contact_params *cp, double gamma_s,
                                                double mu, tb_vec3 n, double delta, double vn,
                                                tb_vec3 w, tb_vec3 wd, tb_vec3 *u, int transverse)
{
    tb_contact_result r;
    /* Eq. 1, unclamped: the damping may make it slightly attractive */
    double fn = cp->kn * delta - cp->gamma_n * vn;
    r.f = v3_scale(n, fn);
    r.diss = cp->gamma_n * vn * vn * cp->dt;
    r.ft = v3(0.0, 0.0, 0.0);
    if (!transverse) return r;

    tb_vec3 vs = v3_sub(w, v3_scale(n, v3_dot(w, n)));
    tb_vec3 vsd = v3_sub(wd, v3_scale(n, v3_dot(wd, n)));
    double cap = mu * fabs(fn);
    /* damping term -gamma_s v^s, capped at mu |f_n| */
    tb_vec3 fd = tb_cap(v3_scale(vsd, -gamma_s), cap);
    r.diss -= v3_dot(fd, vsd) * cp->dt;
    r.ft = fd;
    if (u) {
        tb_vec3 uu = v3_add(*u, v3_scale(vs, cp->dt));
        if (v3_dot(uu, uu) > cp->reset2) {
            r.diss += 0.5 * cp->kg * v3_dot(uu, uu);  /* spring energy dropped */
            uu = v3(0.0, 0.0, 0.0);
        }
        *u = uu;
        tb_vec3 ku = v3_scale(uu, cp->kg);
        tb_vec3 fs = tb_cap(v3_scale(ku, -1.0), cap);
        /* sliding: what the capped spring does not store */
        r.diss -= v3_dot(v3_add(fs, ku), vs) * cp->dt;
        r.ft = v3_add(r.ft, fs);
    }
    r.f = v3_add(r.f, r.ft);
    return r;
}

#endif
