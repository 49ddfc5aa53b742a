#include "forces.h"

#include <omp.h>

#include "pair_contact.h"
#include "pair_pass.h"
#include "wall.h"

tb_contact_params tb_forces_params(const tb_sim *s) { return tb_contact_params_of(&s->scene, s->dt); }

/* Where thread t of T's share of the particles starts: the particles are
 * cut into contiguous shares where the list's entries (most of a pass's
 * work) split evenly. */
static int64_t share_start(const tb_sim *s, int t, int T)
{
    if (t == 0) return 0;
    if (t == T) return s->n;
    const int64_t *is = s->pairs.istart;
    int64_t want = is[s->n] * t / T, lo = 0, hi = s->n;
    while (lo < hi) {   /* the first p with istart[p] >= want */
        int64_t mid = lo + (hi - lo) / 2;
        if (is[mid] < want) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* The sums of the share's particles opened with the pairs whose i lies in
 * an earlier share (their slots, written before the barrier): these
 * partners have the lowest ids, so they come first. */
static void open_sums(tb_sim *s, int64_t p0, int64_t p1)
{
    const tb_pairlist *pl = &s->pairs;
    const int64_t *gs = pl->gstart, *gp = pl->gpair, *is = pl->istart;
    for (int64_t p = p0; p < p1; p++) {
        tb_pair_sum q = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0, 0.0};
        if (p0 > 0) {
            double a = 0.5 * s->dcontact[p];
            /* p's pairs as j, in its partners' order */
            int64_t below_end = gs[p + 1] - (is[p + 1] - is[p]);
            for (int64_t e = gs[p]; e < below_end; e++) {
                int64_t k = -gp[e] - 1;
                if (pl->i[k] >= p0) break;
                if (pl->contact[k] == TB_TOUCH) tb_pair_add_to_j(&q, a, &pl->out[k]);
            }
        }
        s->pair_sum[p] = q;
    }
}

/* The share's particles closed: the pairs whose j lies in a later share
 * (their slots; the highest partner ids, so last), then the boundaries,
 * then gravity; the same order whatever the threads or the list. In
 * chunks: every particle as if no boundary acted (a boundary that does
 * not act adds exact zeros), the few that a boundary may act on listed
 * without a branch and redone with theirs. */
static void close_sums(tb_sim *s, const tb_contact_params *cp, int64_t p0, int64_t p1)
{
    enum { CHUNK = 256 };
    const tb_pairlist *pl = &s->pairs;
    const int64_t *is = pl->istart;
    double g = s->scene.gravity;
    for (int64_t c0 = p0; c0 < p1; c0 += CHUNK) {
        int64_t c1 = c0 + CHUNK < p1 ? c0 + CHUNK : p1;
        int32_t at_wall[CHUNK];
        int nw = 0;
        for (int64_t p = c0; p < c1; p++) {
            tb_pair_sum q = s->pair_sum[p];
            if (p1 < s->n) {
                double a = 0.5 * s->dcontact[p];
                int64_t k = is[p + 1];
                while (k > is[p] && pl->j[k - 1] >= p1) k--;
                for (; k < is[p + 1]; k++) {
                    uint8_t state = pl->contact[k];
                    if (state == TB_TOUCH) tb_pair_add_to_i(&q, a, &pl->out[k]);
                    else if (state == TB_SEPARATED) q.diss += pl->out[k].diss;
                }
                s->pair_sum[p] = q;
            }
            at_wall[nw] = (int32_t)(p - c0);
            nw += tb_wall_may_act(s, p);
            tb_vec3 f = q.f;
            f.y -= s->mass[p] * g;
            s->force[p] = f;
            s->torque[p] = q.t;
            s->p_diss[p] = q.diss;
            s->p_work[p] = 0.0;
            s->p_overlap[p] = q.over;
        }
        for (int w = 0; w < nw; w++) {
            int64_t p = c0 + at_wall[w];
            tb_pair_sum q = s->pair_sum[p];
            tb_wall_result wr = tb_wall_forces(s, cp, p);
            tb_vec3 f = v3_add(q.f, wr.f);
            f.y -= s->mass[p] * g;
            s->force[p] = f;
            s->torque[p] = v3_add(q.t, wr.torque);
            s->p_diss[p] = q.diss + wr.diss;
            s->p_work[p] = wr.work;
            s->p_overlap[p] = q.over > wr.overlap ? q.over : wr.overlap;
        }
    }
}

/* Every pair once (pair_pass.c), each particle's sums in partner-id order,
 * then its boundaries and gravity. A share's pairs reaching into later
 * shares (a few per cent: the ids follow the drum's axis) go first,
 * through their slots; one barrier. */
void tb_forces_compute(tb_sim *s)
{
    tb_contact_params cp = tb_forces_params(s);
#pragma omp parallel if (s->n > TB_PARALLEL_MIN)
    {
        int T = omp_get_num_threads(), t = omp_get_thread_num();
        if (t == 0) s->nthreads_used = T;
        int64_t p0 = share_start(s, t, T), p1 = share_start(s, t + 1, T);
        if (T > 1) {
            tb_pair_pass_share(s, &cp, p0, p1, 1);
#pragma omp barrier
        }
        open_sums(s, p0, p1);
        tb_pair_pass_share(s, &cp, p0, p1, 0);
        close_sums(s, &cp, p0, p1);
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
