/* MODEL.md written out a second time, for the physics tests: a few spheres
 * in the drum, with the pair law (Eq. 1, Eq. 2, the caps, the history u and
 * its resets), the rough wall, the end plates and gravity, stepped by
 * velocity Verlet. Nothing here calls or includes engine code: vectors,
 * geometry, contact-point velocities and torques are derived again from
 * MODEL.md's text, so a test that compares the engine with this is a
 * comparison with the model, not with the engine's own formulas.
 *
 * Derivations (MODEL.md "Pair forces"): n = (r_i - r_j)/|r_i - r_j| points
 * from j to i, so i touches j at its point c_i = r_i - a_i n and j touches i
 * at c_j = r_j + a_j n. A material point at offset q from a centre moves at
 * v + omega x q, so the contact points move at v_i - a_i omega_i x n and
 * v_j + a_j omega_j x n; their difference is MODEL.md's
 * w = v_ij - (a_i omega_i + a_j omega_j) x n. Torques: the force f_t on i
 * acts at -a_i n from its centre, -f_t on j at +a_j n from its centre.
 *
 * Integration (the scheme MODEL.md names, velocity Verlet, in the order of
 * its half steps): kick v, omega by dt/2 with the last forces; drift r by dt;
 * evaluate the forces at the new positions; kick again. Within a force
 * evaluation, Eq. 2's history advances with the half-step velocities (the
 * only ones at hand); which velocities enter the damping terms is MODEL.md's
 * [choice], documented in docs/accuracy.md and the scene key
 * damping_velocity: `half` (the same half-step ones) or `predicted`
 * (v + dt/2 F/m and omega + dt/2 tau/I from the last forces). Both are
 * written here. The first force evaluation, before any step, sees the
 * initial velocities as they are. */
#ifndef TB_MODEL_REF_H
#define TB_MODEL_REF_H

#include <math.h>
#include <string.h>

#define REF_MAX 4

typedef struct rv {
    double x, y, z;
} rv;

static inline rv rv_make(double x, double y, double z) { rv r = {x, y, z}; return r; }
static inline rv rv_plus(rv a, rv b) { return rv_make(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline rv rv_minus(rv a, rv b) { return rv_make(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline rv rv_times(double s, rv a) { return rv_make(s * a.x, s * a.y, s * a.z); }
static inline double rv_dot(rv a, rv b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline double rv_norm(rv a) { return sqrt(rv_dot(a, a)); }
static inline rv rv_cross(rv a, rv b)
{
    return rv_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/* the velocity of the material point at offset q from a centre */
static inline rv rv_point_velocity(rv v, rv omega, rv q) { return rv_plus(v, rv_cross(omega, q)); }
/* t, its magnitude bounded by cap (MODEL.md: each term of Eq. 2 separately) */
static inline rv rv_bounded(rv t, double cap, int *bound)
{
    double m = rv_norm(t);
    if (m > cap) {
        *bound = 1;
        return rv_times(cap / m, t);
    }
    return t;
}

typedef struct ref_sys {
    /* model parameters */
    double kn, gamma_n, kg, reset, dt;
    double gamma_s[REF_MAX][REF_MAX], mu[REF_MAX][REF_MAX];  /* per pair; [p][p] at a boundary */
    double R, L, Omega, g;           /* drum radius, length, angular velocity, gravity */
    int wall_rough, plates_rough, predicted;
    int cap_sum;      /* Eq. 2's two terms bounded as a whole (the reading MODEL.md did not choose) */
    /* particles */
    int n;
    double d[REF_MAX], m[REF_MAX], I[REF_MAX];
    rv r[REF_MAX], v[REF_MAX], w[REF_MAX];       /* w: angular velocity */
    rv f[REF_MAX], tau[REF_MAX];                 /* at the current positions */
    /* histories: pairs i < j, the curved wall, the plates z = 0 and z = L */
    rv u[REF_MAX][REF_MAX], uwall[REF_MAX], uplate[2][REF_MAX];
    long step;
    /* what happened (totals since the start) */
    long pair_contact_steps, wall_contact_steps, plate_contact_steps;
    long resets_threshold, resets_separation, wall_resets_threshold, wall_resets_separation;
    long plate_resets_threshold, plate_resets_separation;
    long damping_bound, spring_bound, free_steps;  /* Eq. 2 terms at / below the cap */
    long sum_bound, sum_only_bound;  /* cap_sum: the sum at the cap; at it while each term is below */
    /* conditioning: the smallest relative distance of a discontinuity's test
     * (touching or not, |u| against the reset) from its threshold; a case
     * whose margin is at round-off level cannot be compared step by step */
    double margin;
    /* sum over force evaluations of dt * delta * n x f_t (pairs): what the
     * model's torques take from the angular momentum about the centre of mass */
    rv lost_L;
    double lost_L_bound;   /* sum of dt * delta * |f_t| */
} ref_sys;

/* MODEL.md "Particles": m = d^3, I = m d^2 / 10. */
static inline void ref_set_particle(ref_sys *S, int p, double d, rv r, rv v, rv w)
{
    S->d[p] = d;
    S->m[p] = d * d * d;
    S->I[p] = S->m[p] * d * d / 10.0;
    S->r[p] = r;
    S->v[p] = v;
    S->w[p] = w;
}

static inline void ref_margin(ref_sys *S, double a, double threshold)
{
    double rel = fabs(a - threshold) / threshold;
    if (rel < S->margin) S->margin = rel;
}

/* Eq. 2 for one contact: u advanced by vs dt, reset past S->reset, then both
 * terms bounded by mu |fn|. Returns f_t; *dropped says a reset happened. */
static inline rv ref_eq2(ref_sys *S, double gs, double mu, double fn, rv vs, rv vsd, rv *u, int *dropped)
{
    rv t = rv_times(-gs, vsd);
    *dropped = 0;
    if (u) {
        *u = rv_plus(*u, rv_times(S->dt, vs));
        ref_margin(S, rv_norm(*u), S->reset);
        if (rv_norm(*u) > S->reset) {
            *u = rv_make(0.0, 0.0, 0.0);
            *dropped = 1;
        }
    }
    double cap = mu * fabs(fn);
    int bd = 0, bs = 0;
    rv spring = u ? rv_times(-S->kg, *u) : rv_make(0.0, 0.0, 0.0);
    if (S->cap_sum) {
        /* the other reading: |f_t| as a whole bounded by mu |f_n| */
        int bsum = 0;
        rv f = rv_bounded(rv_plus(t, spring), cap, &bsum);
        S->sum_bound += bsum;
        S->sum_only_bound += bsum && rv_norm(t) <= cap && rv_norm(spring) <= cap;
        S->free_steps += !bsum;
        return f;
    }
    rv fd = rv_bounded(t, cap, &bd);
    rv fs = rv_make(0.0, 0.0, 0.0);
    if (u) fs = rv_bounded(spring, cap, &bs);
    S->damping_bound += bd;
    S->spring_bound += bs;
    S->free_steps += !bd && !bs;
    return rv_plus(fd, fs);
}

static inline rv ref_tangential(rv a, rv n) { return rv_minus(a, rv_times(rv_dot(a, n), n)); }

/* One boundary contact of p: n from the boundary to p, overlap delta, vb the
 * boundary's velocity at the contact point; u NULL on a smooth boundary. */
static inline void ref_boundary(ref_sys *S, int p, rv n, double delta, rv vb, rv *u, int rough,
                                const rv *vd, const rv *wd, long *thr)
{
    double a = 0.5 * S->d[p];
    rv q = rv_times(-a, n);   /* contact point from the centre */
    double fn = S->kn * delta - S->gamma_n * rv_dot(n, rv_minus(vd[p], vb));
    rv f = rv_times(fn, n);
    if (rough) {
        rv wv = rv_minus(rv_point_velocity(S->v[p], S->w[p], q), vb);
        rv wvd = rv_minus(rv_point_velocity(vd[p], wd[p], q), vb);
        int dropped;
        rv ft = ref_eq2(S, S->gamma_s[p][p], S->mu[p][p], fn, ref_tangential(wv, n),
                        ref_tangential(wvd, n), u, &dropped);
        *thr += dropped;
        f = rv_plus(f, ft);
        S->tau[p] = rv_plus(S->tau[p], rv_cross(q, ft));
    }
    S->f[p] = rv_plus(S->f[p], f);
}

static inline void ref_separate(rv *u, long *count)
{
    if (u->x != 0.0 || u->y != 0.0 || u->z != 0.0) {
        *u = rv_make(0.0, 0.0, 0.0);
        (*count)++;
    }
}

/* All forces and torques at the current positions; vd, wd: the velocities of
 * the damping terms. */
static inline void ref_forces(ref_sys *S, const rv *vd, const rv *wd)
{
    for (int p = 0; p < S->n; p++) {
        S->f[p] = rv_make(0.0, -S->m[p] * S->g, 0.0);
        S->tau[p] = rv_make(0.0, 0.0, 0.0);
    }
    for (int i = 0; i < S->n; i++)
        for (int j = i + 1; j < S->n; j++) {
            rv rij = rv_minus(S->r[i], S->r[j]);
            double dist = rv_norm(rij), dij = 0.5 * (S->d[i] + S->d[j]);
            ref_margin(S, dist, dij);
            if (dist >= dij) {
                ref_separate(&S->u[i][j], &S->resets_separation);
                continue;
            }
            S->pair_contact_steps++;
            rv n = rv_times(1.0 / dist, rij);
            double delta = dij - dist, ai = 0.5 * S->d[i], aj = 0.5 * S->d[j];
            rv qi = rv_times(-ai, n), qj = rv_times(aj, n);
            /* Eq. 1 */
            double fn = S->kn * delta - S->gamma_n * rv_dot(n, rv_minus(vd[i], vd[j]));
            /* Eq. 2: contact-point velocities, half step (history) and damping's */
            rv wv = rv_minus(rv_point_velocity(S->v[i], S->w[i], qi),
                             rv_point_velocity(S->v[j], S->w[j], qj));
            rv wvd = rv_minus(rv_point_velocity(vd[i], wd[i], qi), rv_point_velocity(vd[j], wd[j], qj));
            int dropped;
            rv ft = ref_eq2(S, S->gamma_s[i][j], S->mu[i][j], fn, ref_tangential(wv, n),
                            ref_tangential(wvd, n), &S->u[i][j], &dropped);
            S->resets_threshold += dropped;
            rv f = rv_plus(rv_times(fn, n), ft);
            S->f[i] = rv_plus(S->f[i], f);
            S->f[j] = rv_minus(S->f[j], f);
            S->tau[i] = rv_plus(S->tau[i], rv_cross(qi, ft));
            S->tau[j] = rv_plus(S->tau[j], rv_cross(qj, rv_times(-1.0, ft)));
            rv nxft = rv_cross(n, ft);
            S->lost_L = rv_plus(S->lost_L, rv_times(S->dt * delta, nxft));
            S->lost_L_bound += S->dt * delta * rv_norm(ft);
        }
    for (int p = 0; p < S->n; p++) {
        /* curved wall: the partner of infinite mass, n = -rho_hat */
        double a = 0.5 * S->d[p];
        double rho = hypot(S->r[p].x, S->r[p].y), delta = rho + a - S->R;
        ref_margin(S, rho + a, S->R);
        if (delta > 0.0) {
            S->wall_contact_steps++;
            rv rhat = rv_make(S->r[p].x / rho, S->r[p].y / rho, 0.0);
            rv vb = rv_cross(rv_make(0.0, 0.0, S->Omega), rv_times(S->R, rhat));
            ref_boundary(S, p, rv_times(-1.0, rhat), delta, vb, S->wall_rough ? &S->uwall[p] : NULL,
                         S->wall_rough, vd, wd, &S->wall_resets_threshold);
        } else {
            ref_separate(&S->uwall[p], &S->wall_resets_separation);
        }
        /* end plates: n = +z at z = 0, -z at z = L; a rough plate turns with the drum */
        for (int side = 0; side < 2; side++) {
            double dz = side == 0 ? a - S->r[p].z : S->r[p].z + a - S->L;
            ref_margin(S, side == 0 ? S->r[p].z : S->r[p].z + a, side == 0 ? a : S->L);
            if (dz > 0.0) {
                S->plate_contact_steps++;
                rv cp = rv_make(S->r[p].x, S->r[p].y, side == 0 ? 0.0 : S->L);
                rv vb = S->plates_rough ? rv_cross(rv_make(0.0, 0.0, S->Omega), cp) : rv_make(0.0, 0.0, 0.0);
                ref_boundary(S, p, rv_make(0.0, 0.0, side == 0 ? 1.0 : -1.0), dz, vb,
                             S->plates_rough ? &S->uplate[side][p] : NULL, S->plates_rough, vd, wd,
                             &S->plate_resets_threshold);
            } else {
                ref_separate(&S->uplate[side][p], &S->plate_resets_separation);
            }
        }
    }
}

/* The forces before the first step: the velocities are full-step ones. */
static inline void ref_start(ref_sys *S)
{
    S->margin = INFINITY;
    ref_forces(S, S->v, S->w);
}

static inline void ref_kick(ref_sys *S)
{
    for (int p = 0; p < S->n; p++) {
        S->v[p] = rv_plus(S->v[p], rv_times(0.5 * S->dt / S->m[p], S->f[p]));
        S->w[p] = rv_plus(S->w[p], rv_times(0.5 * S->dt / S->I[p], S->tau[p]));
    }
}

static inline void ref_step(ref_sys *S)
{
    ref_kick(S);
    for (int p = 0; p < S->n; p++) S->r[p] = rv_plus(S->r[p], rv_times(S->dt, S->v[p]));
    S->step++;
    rv vd[REF_MAX], wd[REF_MAX];
    for (int p = 0; p < S->n; p++) {
        vd[p] = S->v[p];
        wd[p] = S->w[p];
        if (S->predicted) {
            vd[p] = rv_plus(vd[p], rv_times(0.5 * S->dt / S->m[p], S->f[p]));
            wd[p] = rv_plus(wd[p], rv_times(0.5 * S->dt / S->I[p], S->tau[p]));
        }
    }
    ref_forces(S, vd, wd);
    ref_kick(S);
}

/* Angular momentum about the centre of mass: orbital plus spin. */
static inline rv ref_angular_momentum(const double *m, const double *I, const rv *r, const rv *v,
                                      const rv *w, int n)
{
    double M = 0.0;
    rv c = rv_make(0.0, 0.0, 0.0), P = rv_make(0.0, 0.0, 0.0);
    for (int p = 0; p < n; p++) {
        M += m[p];
        c = rv_plus(c, rv_times(m[p], r[p]));
        P = rv_plus(P, rv_times(m[p], v[p]));
    }
    c = rv_times(1.0 / M, c);
    rv V = rv_times(1.0 / M, P);
    rv Lt = rv_make(0.0, 0.0, 0.0);
    for (int p = 0; p < n; p++) {
        Lt = rv_plus(Lt, rv_times(m[p], rv_cross(rv_minus(r[p], c), rv_minus(v[p], V))));
        Lt = rv_plus(Lt, rv_times(I[p], w[p]));
    }
    return Lt;
}

#endif
