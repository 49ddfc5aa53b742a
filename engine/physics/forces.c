#include "forces.h"

#include <omp.h>

#include "pair_contact.h"
#include "pair_pass.h"
#include "wall.h"

tb_contact_params tb_forces_params(const tb_sim *s) { return tb_contact_params_of(&s->scene, s->dt); }

/* The end of tb_det_sum's block b of n values (it starts at b TB_DET_BLOCK). */
static int64_t det_block_end(int64_t n, int64_t b)
{
    return (b + 1) * TB_DET_BLOCK < n ? (b + 1) * TB_DET_BLOCK : n;
}

/* Block b of x[0 .. n-1], summed in order. */
static double det_block(const double *x, int64_t n, int64_t b)
{
    int64_t lo = b * TB_DET_BLOCK, hi = det_block_end(n, b);
    double acc = 0.0;
    for (int64_t q = lo; q < hi; q++) acc += x[q];
    return acc;
}

/* Block b of the step's dissipation and wall work into block_sums. */
static void det_blocks_of(tb_sim *s, int64_t b)
{
    s->block_sums[2 * b] = det_block(s->p_diss, s->n, b);
    s->block_sums[2 * b + 1] = det_block(s->p_work, s->n, b);
}

/* Whether block b straddles two of the last force pass's shares. */
static int block_straddles(const tb_sim *s, int64_t b)
{
    int64_t lo = b * TB_DET_BLOCK, hi = det_block_end(s->n, b);
    for (int t = 1; t < s->nthreads_used; t++)
        if (s->share_start[t] > lo && s->share_start[t] < hi) return 1;
    return 0;
}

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

/* The entries of the share p0 .. p1-1 whose j lies beyond it (the tail of
 * each i's entries, sorted by j), in list order, into ks (room: the
 * share's entries); returns their count. */
static int64_t list_beyond(const tb_sim *s, int64_t p0, int64_t p1, int64_t *ks)
{
    const int64_t *is = s->pairs.istart;
    const int32_t *pj = s->pairs.j;
    int64_t n = 0;
    for (int64_t p = p0; p < p1; p++) {
        int64_t k = is[p + 1];
        while (k > is[p] && pj[k - 1] >= p1) k--;
        for (; k < is[p + 1]; k++) ks[n++] = k;
    }
    return n;
}

/* The sums of the share's particles (zero: the last pass's close_sums
 * cleared them once read) opened with the pairs whose i lies in
 * an earlier share (the listed pairs of threads 0 .. t-1, written before
 * the barrier): these partners have the lowest ids, so they come first,
 * and the lists in thread order are in i order. */
static void open_sums(tb_sim *s, int t, int64_t p0, int64_t p1)
{
    const tb_pairlist *pl = &s->pairs;
    for (int u = 0; u < t; u++) {
        const int64_t *ks = pl->beyond + pl->istart[s->share_start[u]];
        for (int64_t c = 0; c < s->beyond_n[u]; c++) {
            int64_t k = ks[c];
            int32_t j = pl->j[k];
            if (j >= p0 && j < p1 && pl->contact[k] == TB_TOUCH)
                tb_pair_add_to_j(&s->pair_sum[j], 0.5 * s->dcontact[j], &pl->out[k]);
        }
    }
}

/* The share's tb_det_sum blocks of the step's dissipation and wall work
 * that lie inside it, summed as close_sums comes to their particles (in
 * order, from 0.0, as det_block sums); the particles of the blocks that
 * straddle two shares go to p_diss, p_work for the sum after the join. */
typedef struct block_acc {
    int64_t lo, hi;       /* the particles of the inside blocks */
    int64_t b;            /* the block being summed (-1: none yet) */
    double diss, work;
} block_acc;

static block_acc block_acc_of(const tb_sim *s, int64_t p0, int64_t p1)
{
    int64_t lo = (p0 + TB_DET_BLOCK - 1) / TB_DET_BLOCK * TB_DET_BLOCK;
    int64_t hi = p1 == s->n ? p1 : p1 / TB_DET_BLOCK * TB_DET_BLOCK;
    block_acc a = {lo, hi > lo ? hi : lo, -1, 0.0, 0.0};
    return a;
}

static void block_acc_flush(tb_sim *s, block_acc *a)
{
    if (a->b < 0) return;
    s->block_sums[2 * a->b] = a->diss;
    s->block_sums[2 * a->b + 1] = a->work;
}

TB_INLINE void block_acc_add(tb_sim *s, block_acc *a, int64_t p, double diss, double work)
{
    if (p < a->lo || p >= a->hi) {
        s->p_diss[p] = diss;
        s->p_work[p] = work;
        return;
    }
    if (p % TB_DET_BLOCK == 0) {
        block_acc_flush(s, a);
        a->b = p / TB_DET_BLOCK;
        a->diss = a->work = 0.0;
    }
    a->diss += diss;
    a->work += work;
}

/* The share's particles closed: their pairs whose j lies in a later share
 * (their slots; the highest partner ids, so last; the list is in (i, j)
 * order), then the boundaries, then gravity; the same order whatever the
 * threads or the list. In chunks: every particle as if no boundary acted
 * (a boundary that does not act adds exact zeros), the few that a
 * boundary may act on listed without a branch and redone with theirs;
 * then the chunk's dissipation, wall work and largest overlap taken (in
 * particle order), its sums cleared for the next pass and fn on the
 * chunk, while its lines are in cache. Returns the share's largest
 * overlap, and in *over_at its first particle with it (p0 if none). */
static double close_sums(tb_sim *s, const tb_contact_params *cp, int t, int64_t p0, int64_t p1,
                         tb_share_fn fn, void *ctx, int64_t *over_at)
{
    enum { CHUNK = 256 };
    const tb_pairlist *pl = &s->pairs;
    const int64_t *ks = pl->beyond + pl->istart[p0];
    for (int64_t c = 0; c < s->beyond_n[t]; c++) {
        int64_t k = ks[c];
        int32_t i = pl->i[k];
        uint8_t state = pl->contact[k];
        if (state == TB_TOUCH) tb_pair_add_to_i(&s->pair_sum[i], 0.5 * s->dcontact[i], &pl->out[k]);
        else if (state == TB_SEPARATED) s->pair_sum[i].diss += pl->out[k].diss;
    }
    double g = s->scene.gravity, over = 0.0;
    *over_at = p0;
    block_acc acc = block_acc_of(s, p0, p1);
    for (int64_t c0 = p0; c0 < p1; c0 += CHUNK) {
        int64_t c1 = c0 + CHUNK < p1 ? c0 + CHUNK : p1;
        int32_t at_wall[CHUNK];
        double diss[CHUNK], work[CHUNK], overlap[CHUNK];
        int nw = 0;
        for (int64_t p = c0; p < c1; p++) {
            tb_pair_sum q = s->pair_sum[p];
            at_wall[nw] = (int32_t)(p - c0);
            nw += tb_wall_may_act(s, p);
            tb_vec3 f = q.f;
            f.y -= s->mass[p] * g;
            s->force[p] = f;
            s->torque[p] = q.t;
            diss[p - c0] = q.diss;
            work[p - c0] = 0.0;
            overlap[p - c0] = q.over;
        }
        for (int w = 0; w < nw; w++) {
            int64_t p = c0 + at_wall[w];
            tb_pair_sum q = s->pair_sum[p];
            tb_wall_result wr = tb_wall_forces(s, cp, p);
            tb_vec3 f = v3_add(q.f, wr.f);
            f.y -= s->mass[p] * g;
            s->force[p] = f;
            s->torque[p] = v3_add(q.t, wr.torque);
            diss[at_wall[w]] = q.diss + wr.diss;
            work[at_wall[w]] = wr.work;
            overlap[at_wall[w]] = q.over > wr.overlap ? q.over : wr.overlap;
        }
        for (int64_t p = c0; p < c1; p++) {
            block_acc_add(s, &acc, p, diss[p - c0], work[p - c0]);
            if (overlap[p - c0] > over) {
                over = overlap[p - c0];
                *over_at = p;
            }
            s->pair_sum[p] = tb_pair_sum_zero;
        }
        if (fn) fn(s, t, c0, c1, ctx);
    }
    block_acc_flush(s, &acc);
    return over;
}

/* Every pair once (pair_pass.c), each particle's sums in partner-id order,
 * then its boundaries and gravity. A share's pairs reaching into later
 * shares (a few per cent: the ids follow the drum's axis) go first,
 * through their slots; one barrier. At most TB_MAX_SHARES threads. */
void tb_forces_compute(tb_sim *s) { tb_forces_compute_then(s, NULL, NULL); }

void tb_forces_compute_then(tb_sim *s, tb_share_fn fn, void *ctx)
{
    tb_contact_params cp = tb_forces_params(s);
    int nt = omp_get_max_threads() < TB_MAX_SHARES ? omp_get_max_threads() : TB_MAX_SHARES;
    int64_t nb = tb_det_blocks(s->n);
#pragma omp parallel if (s->n > TB_PARALLEL_MIN) num_threads(nt)
    {
        int T = omp_get_num_threads(), t = omp_get_thread_num();
        if (t == 0) s->nthreads_used = T;
        int64_t p0 = share_start(s, t, T), p1 = share_start(s, t + 1, T);
        s->share_start[t] = p0;
        s->beyond_n[t] = 0;
        if (T > 1) {
            int64_t *ks = s->pairs.beyond + s->pairs.istart[p0];
            s->beyond_n[t] = list_beyond(s, p0, p1, ks);
            tb_pair_pass_listed(s, &cp, ks, s->beyond_n[t]);
#pragma omp barrier
        }
        open_sums(s, t, p0, p1);
        tb_pair_pass_inside(s, &cp, p0, p1);
        /* the step's dissipation and wall work: tb_det_sum's blocks that
         * lie inside the share summed there (no barrier); the few that
         * straddle two shares after the join */
        s->share_over[t] = close_sums(s, &cp, t, p0, p1, fn, ctx, &s->share_over_at[t]);
    }
    double diss = 0.0, work = 0.0, over = 0.0;
    for (int64_t b = 0; b < nb; b++) {
        if (block_straddles(s, b)) det_blocks_of(s, b);
        diss += s->block_sums[2 * b];
        work += s->block_sums[2 * b + 1];
    }
    s->dissipated += diss;
    s->work_wall += work;
    int64_t over_at = 0;
    for (int t = 0; t < s->nthreads_used; t++)
        if (s->share_over[t] > over) {
            over = s->share_over[t];
            over_at = s->share_over_at[t];
        }
    s->step_overlap = over;
    s->step_overlap_at = over_at;
    if (over > s->max_overlap) s->max_overlap = over;
}

double tb_det_sum(const double *x, int64_t n)
{
    int64_t nb = tb_det_blocks(n);
    double total = 0.0;
    /* blocks are summed in parallel, block sums in order: fixed rounding */
    double partial[64];
    for (int64_t b0 = 0; b0 < nb; b0 += 64) {
        int64_t bn = nb - b0 < 64 ? nb - b0 : 64;
#pragma omp parallel for schedule(static) if (n > 16 * TB_DET_BLOCK)
        for (int64_t b = 0; b < bn; b++) partial[b] = det_block(x, n, b0 + b);
        for (int64_t b = 0; b < bn; b++) total += partial[b];
    }
    return total;
}
