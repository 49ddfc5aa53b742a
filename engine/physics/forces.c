#include "forces.h"

#include <math.h>
#include <omp.h>

#include "pair_contact.h"
#include "pair_lanes.h"
#include "wall.h"

tb_contact_params tb_forces_params(const tb_sim *s) { return tb_contact_params_of(&s->scene, s->dt); }

/* Pair k on the scalar path: pair_contact.h's contact for particles i < j,
 * result stored in slot k. transverse/history/predicted are constants at
 * each call site, so the compiler drops what a scene does not need.
 * predicted: the damping terms see s->vel_damp/omega_damp (full step,
 * predicted), otherwise the half-step velocities that also advance u. */
static inline __attribute__((always_inline)) void pair_force(tb_sim *s, const tb_contact_params *cp,
                              const tb_pair_view *pv, int64_t k, int transverse, int history,
                              int predicted)
{
    tb_pairlist *pl = &s->pairs;
    int32_t i = pl->i[k], j = pl->j[k];
    tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
    double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
    if (!tb_pair_touching(r, dij)) {
        pl->contact[k] = TB_APART;
        if (history) tb_pair_separate(pl, k, cp->kg);
        return;
    }
    tb_pair_in in = tb_pair_inputs(pv, i, j, r, dij, transverse, predicted);
    tb_pair_eval(cp, &in, history ? &pl->u[k] : NULL, transverse, history, 1, &pl->out[k]);
    pl->contact[k] = TB_TOUCH;
}

#define PAIR_LOOP(T, H, P)                                        \
    do {                                                          \
        _Pragma("omp for schedule(static)")                       \
        for (int64_t k = 0; k < m; k++) pair_force(s, cp, &pv, k, T, H, P); \
    } while (0)

static void pair_pass(tb_sim *s, const tb_contact_params *cp)
{
    int64_t m = s->pairs.n;
    int pred = s->vel_damp != NULL;
    tb_pair_view pv = tb_pair_view_of(s);   /* once per pass, not per pair */
    if (s->has_history && !s->pairs_scalar) {
        tb_pair_lanes_pass(s, cp);
    } else if (s->has_history) {
        if (pred) PAIR_LOOP(1, 1, 1); else PAIR_LOOP(1, 1, 0);
    } else if (s->has_transverse) {
        if (pred) PAIR_LOOP(1, 0, 1); else PAIR_LOOP(1, 0, 0);
    } else {
        if (pred) PAIR_LOOP(0, 0, 1); else PAIR_LOOP(0, 0, 0);
    }
}

/* Per particle: pair forces in partner-id order, then the boundaries, then
 * gravity; the same order whatever the threads or the list. */
static void gather_pass(tb_sim *s, const tb_contact_params *cp)
{
    const tb_pairlist *pl = &s->pairs;
    double g = s->scene.gravity;
#pragma omp for schedule(static)
    for (int64_t p = 0; p < s->n; p++) {
        tb_vec3 f = {0.0, 0.0, 0.0}, t = {0.0, 0.0, 0.0};
        double ap = 0.5 * s->dcontact[p];
        double diss = 0.0, over = 0.0;
        for (int64_t e = pl->gstart[p]; e < pl->gstart[p + 1]; e++) {
            int64_t sk = pl->gpair[e];
            int64_t k = sk > 0 ? sk - 1 : -sk - 1;
            /* selects, not branches: whether a pair touches is a coin flip
             * the branch predictor loses; out[k] is always initialised */
            uint8_t state = pl->contact[k];
            const tb_pair_out *o = &pl->out[k];
            int touch = state == TB_TOUCH, mine = sk > 0;
            /* each pair's dissipation and overlap counted once, at its i */
            double dk = o->diss;
            diss = mine && state != TB_APART ? diss + dk : diss;
            double ok = o->overlap;
            over = mine && touch && ok > over ? ok : over;
            tb_vec3 fk = o->f;
            tb_vec3 fplus = v3_add(f, fk), fminus = v3_sub(f, fk);
            tb_vec3 tnew = v3_add(t, tb_pair_torque(ap, o, mine));
            f = touch ? (mine ? fplus : fminus) : f;
            t = touch ? tnew : t;
        }
        tb_wall_result wr = tb_wall_forces(s, cp, p);
        f = v3_add(f, wr.f);
        t = v3_add(t, wr.torque);
        f.y -= s->mass[p] * g;
        s->force[p] = f;
        s->torque[p] = t;
        s->p_diss[p] = diss + wr.diss;
        s->p_work[p] = wr.work;
        s->p_overlap[p] = over > wr.overlap ? over : wr.overlap;
    }
}

void tb_forces_compute(tb_sim *s)
{
    tb_contact_params cp = tb_forces_params(s);
#pragma omp parallel if (s->n > TB_PARALLEL_MIN)
    {
#pragma omp single
        s->nthreads_used = omp_get_num_threads();
        pair_pass(s, &cp);   /* implicit barrier at the end of each omp for */
        gather_pass(s, &cp);
    }
    s->dissipated += tb_det_sum(s->p_diss, s->n);
    s->work_wall += tb_det_sum(s->p_work, s->n);
    double over = 0.0;
#pragma omp parallel for schedule(static) reduction(max : over) if (s->n > TB_PARALLEL_MIN)
    for (int64_t p = 0; p < s->n; p++)
        if (s->p_overlap[p] > over) over = s->p_overlap[p];
    s->step_overlap = over;
    if (over > s->max_overlap) s->max_overlap = over;
}

double tb_det_sum(const double *x, int64_t n)
{
    enum { BLOCK = 4096 };
    int64_t nb = (n + BLOCK - 1) / BLOCK;
    double total = 0.0;
    /* blocks are summed in parallel, block sums in order: fixed rounding */
    double partial[64];
    for (int64_t b0 = 0; b0 < nb; b0 += 64) {
        int64_t bn = nb - b0 < 64 ? nb - b0 : 64;
#pragma omp parallel for schedule(static) if (n > 16 * BLOCK)
        for (int64_t b = 0; b < bn; b++) {
            int64_t lo = (b0 + b) * BLOCK, hi = lo + BLOCK < n ? lo + BLOCK : n;
            double acc = 0.0;
            for (int64_t q = lo; q < hi; q++) acc += x[q];
            partial[b] = acc;
        }
        for (int64_t b = 0; b < bn; b++) total += partial[b];
    }
    return total;
}
