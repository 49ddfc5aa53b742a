/* One particle pair's contact, written once for the three places that
 * evaluate one: the force pass's scalar path (forces.c), its lane kernel
 * (pair_lanes.c: TB_LANES contacts side by side) and ARKODE's rates
 * (arkode.c). tb_pair_inputs gathers what the contact law needs from the
 * particles' state into a tb_pair_in; tb_pair_eval turns that into the
 * contact's force, torque lever, dissipation and overlap (contact.h's law
 * on contact_geometry.h's geometry). A new input of the law is a field of
 * tb_pair_in, listed in TB_PAIR_IN_FIELDS (which also lays out the lane
 * kernel's arrays) and filled in tb_pair_inputs: this file only. */
#ifndef TB_PAIR_CONTACT_H
#define TB_PAIR_CONTACT_H

#include "contact_geometry.h"

/* The particles' state a pair contact reads: positions, velocities and
 * spins (the force pass's half-step ones, or ARKODE's state), and the
 * velocities the damping terms see (NULL: the same; [run]
 * damping_velocity = predicted gives the full-step prediction). */
typedef struct tb_pair_view {
    const tb_vec3 *pos, *vel, *omega;
    const tb_vec3 *vel_damp, *omega_damp;
    const double *dcontact;
    const int32_t *species;
    const tb_scene *scene;
} tb_pair_view;

/* A force pass's view of s: its half-step state and, when the scene asks
 * for it, the predicted velocities for the damping. */
TB_INLINE tb_pair_view tb_pair_view_of(const tb_sim *s)
{
    tb_pair_view pv = {s->pos, s->vel, s->omega, s->vel_damp, s->omega_damp, s->dcontact,
                       s->species, &s->scene};
    return pv;
}

/* The inputs of one contact of particles i < j. */
typedef struct tb_pair_in {
    tb_vec3 r;          /* pos_i - pos_j */
    double dij;         /* contact distance (d_i + d_j) / 2 */
    tb_vec3 v, vd;      /* vel_i - vel_j; the damping's */
    tb_vec3 s, sd;      /* a_i omega_i + a_j omega_j; the damping's */
    double gs, mu;      /* gamma_s and mu of the species pair */
} tb_pair_in;

/* Every field of tb_pair_in, vectors V3 and scalars S (the lane kernel's
 * arrays are generated from it). */
#define TB_PAIR_IN_FIELDS(V3, S) V3(r) S(dij) V3(v) V3(vd) V3(s) V3(sd) S(gs) S(mu)

/* One pair's share of a force pass: what it adds to each of its two
 * particles' sums (tb_pair_add_to_i/_j), and its slot in the pair list (a
 * cache line) when the two lie in different threads' shares. */
typedef struct tb_pair_out {
    tb_vec3 f;          /* total force on i (minus on j) */
    tb_vec3 nxft;       /* n x f_t: the torques' lever (tb_pair_torque) */
    double diss;        /* energy dissipated in this contact in this step */
    double overlap;     /* overlap / d_ij */
} tb_pair_out;

/* Every field of tb_pair_out, as TB_PAIR_IN_FIELDS. */
#define TB_PAIR_OUT_FIELDS(V3, S) V3(f) V3(nxft) S(diss) S(overlap)

/* The lists above name every field (all doubles). */
#define TB_COUNT_V3_(q) +3
#define TB_COUNT_S_(q) +1
_Static_assert(sizeof(tb_pair_in) == sizeof(double) * (0 TB_PAIR_IN_FIELDS(TB_COUNT_V3_, TB_COUNT_S_)),
               "TB_PAIR_IN_FIELDS must list every field of tb_pair_in");
_Static_assert(sizeof(tb_pair_out) == sizeof(double) * (0 TB_PAIR_OUT_FIELDS(TB_COUNT_V3_, TB_COUNT_S_)),
               "TB_PAIR_OUT_FIELDS must list every field of tb_pair_out");

/* The inputs of the contact i, j, whose r = pos_i - pos_j and dij are known
 * (the touching test needs them first). Without transverse forces the spins
 * and Eq. 2's coefficients are not read (0). predicted: whether pv has the
 * damping's velocities (a constant at the hot call sites, as transverse). */
TB_INLINE tb_pair_in tb_pair_inputs(const tb_pair_view *pv, int32_t i, int32_t j, tb_vec3 r,
                                    double dij, int transverse, int predicted)
{
    tb_pair_in in;
    in.r = r;
    in.dij = dij;
    in.v = v3_sub(pv->vel[i], pv->vel[j]);
    in.vd = predicted ? v3_sub(pv->vel_damp[i], pv->vel_damp[j]) : in.v;
    in.s = in.sd = v3(0.0, 0.0, 0.0);
    in.gs = in.mu = 0.0;
    if (transverse) {
        double ai = 0.5 * pv->dcontact[i], aj = 0.5 * pv->dcontact[j];
        in.s = tb_pair_spin(ai, pv->omega[i], aj, pv->omega[j]);
        in.sd = predicted ? tb_pair_spin(ai, pv->omega_damp[i], aj, pv->omega_damp[j]) : in.s;
        int ci = pv->species[i], cj = pv->species[j];
        in.gs = pv->scene->gamma_s_pair[ci][cj];
        in.mu = pv->scene->mu_pair[ci][cj];
    }
    return in;
}

/* The contact of a touching pair: the law (contact.h) with u its history
 * (NULL when not kept; advance as in tb_contact_law), the result in *o
 * (the pair slot: force on i, n x f_t for the torques, diss, overlap).
 * Returns v^s, du/dt (ARKODE's rate of u). */
TB_INLINE tb_vec3 tb_pair_eval(const tb_contact_params *cp, const tb_pair_in *in, tb_vec3 *u,
                               int transverse, int history, int advance, tb_pair_out *o)
{
    tb_contact_geom g = tb_pair_geometry(in->r, in->dij);
    double vn = v3_dot(g.n, in->vd);
    tb_vec3 w = in->v, wd = in->vd;
    if (transverse) {
        w = tb_pair_contact_velocity(in->v, in->s, g.n);
        wd = tb_pair_contact_velocity(in->vd, in->sd, g.n);
    }
    tb_contact_result res = tb_contact_law(cp, in->gs, in->mu, g.n, g.delta, vn, w, wd, u,
                                           transverse, history, advance);
    o->f = res.f;
    o->nxft = v3_cross(g.n, res.ft);
    o->diss = res.diss;
    o->overlap = g.delta / in->dij;
    return res.vs;
}

/* The torque of the pair contact o on its particle i (is_i) or j, of
 * contact radius a. Today the same lever for both (contact.h's
 * tb_contact_torque: f_t acts at -a_i n on i, -f_t at +a_j n on j); a term
 * with a couple of its own (rolling resistance) adds it here, + on i and -
 * on j, from a field of the slot. */
TB_INLINE tb_vec3 tb_pair_torque(double a, const tb_pair_out *o, int is_i)
{
    (void)is_i;
    return tb_contact_torque(a, o->nxft);
}

/* A particle's sums over its pair contacts in one force pass, taken in
 * partner-id order (forces.c): force, torque, the dissipation and the
 * largest overlap of the pairs where it is i. One cache line. */
typedef struct tb_pair_sum {
    tb_vec3 f, t;
    double diss, over;
} tb_pair_sum;

/* Sums before any pair: the force pass leaves every particle's so. */
static const tb_pair_sum tb_pair_sum_zero = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0, 0.0};

/* A touching pair's slot o added to the sums q of its i (contact radius
 * a): each pair's dissipation and overlap are counted once, at its i. */
TB_INLINE void tb_pair_add_to_i(tb_pair_sum *q, double a, const tb_pair_out *o)
{
    q->f = v3_add(q->f, o->f);
    q->t = v3_add(q->t, tb_pair_torque(a, o, 1));
    q->diss += o->diss;
    q->over = o->overlap > q->over ? o->overlap : q->over;
}

/* The same slot added to the sums of its j: the opposite force. */
TB_INLINE void tb_pair_add_to_j(tb_pair_sum *q, double a, const tb_pair_out *o)
{
    q->f = v3_sub(q->f, o->f);
    q->t = v3_add(q->t, tb_pair_torque(a, o, 0));
}

#endif
