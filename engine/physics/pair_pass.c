#include "pair_pass.h"

#include "pair_contact.h"
#include "pair_lanes.h"

/* Entries per block: a block's touching pairs go through the contact
 * TB_LANES at a time and are summed in the block's order. */
#define BLOCK 256

/* A block's pairs that came apart this step with a history: their
 * dropped spring energy, summed at their i in list order among the
 * touching pairs (only a pair inside the share is kept here). */
typedef struct separated {
    int n, next;
    int64_t at[BLOCK];
    double diss[BLOCK];
} separated;

/* The separated pairs of the block before entry `before` added to their
 * i's sums. */
TB_INLINE void add_separated(tb_sim *s, separated *sp, int64_t before)
{
    for (; sp->next < sp->n && sp->at[sp->next] < before; sp->next++)
        s->pair_sum[s->pairs.i[sp->at[sp->next]]].diss += sp->diss[sp->next];
}

/* Where a touching pair's results go: into both particles' sums (inside
 * the share) or into its slot (listed). */
TB_INLINE void add_touching(tb_sim *s, int64_t k, const tb_pair_out *o, int listed)
{
    tb_pairlist *pl = &s->pairs;
    if (listed) {
        pl->out[k] = *o;
        return;
    }
    int32_t i = pl->i[k], j = pl->j[k];
    tb_pair_add_to_i(&s->pair_sum[i], 0.5 * s->dcontact[i], o);
    tb_pair_add_to_j(&s->pair_sum[j], 0.5 * s->dcontact[j], o);
}

/* The touching test of a block of entries: e0 .. e1-1 themselves, or
 * (listed) the entries ks[e0 .. e1-1]; unlisted, those whose j >= p1 are
 * skipped (a tail of each i's entries, another pass's). The touching
 * ones' entries into touch (the count returned), contact[k] for each, and
 * the separation reset of those that came apart holding a history (into
 * sp, or the slot when listed). Branch-free but for the rare entry whose
 * contact ends. */
TB_INLINE int touching_entries(tb_sim *s, const tb_contact_params *cp, int64_t e0, int64_t e1,
                               const int64_t *restrict ks, int64_t p1, int listed, int history,
                               int64_t *restrict touch, separated *restrict sp)
{
    /* the arrays in locals, restrict: the byte stores to contact would
     * otherwise make the compiler reload every pointer at each entry */
    const int32_t *restrict pi = s->pairs.i, *restrict pj = s->pairs.j;
    const tb_vec3 *restrict pos = s->pos;
    const double *restrict dc = s->dcontact;
    uint8_t *restrict contact = s->pairs.contact;
    tb_vec3 *restrict u = s->pairs.u;
    int nt = 0;
    sp->n = sp->next = 0;
    for (int64_t e = e0; e < e1; e++) {
        int64_t k = listed ? ks[e] : e;
        int32_t i = pi[k], j = pj[k];
        if (!listed && j >= p1) continue;
        int touching = tb_pair_touching(v3_sub(pos[i], pos[j]), tb_pair_dij(dc[i], dc[j]));
        touch[nt] = k;
        nt += touching;
        /* a history is held only where the last pass found a contact (or
         * the list build found one held: contact[k] = TB_TOUCH), so only
         * a contact that ended looks at u. The two tests as integers, one
         * rarely taken branch: GCC turns boolean forms back into a branch
         * on touching, a coin flip mispredicted at every other entry. */
        uint32_t ended = ((uint32_t)contact[k] & (uint32_t)TB_TOUCH) & ((uint32_t)touching ^ 1u);
        contact[k] = touching ? TB_TOUCH : TB_APART;
        if (__builtin_expect(history && ended, 0)) {
            double d = 0.0;
            if (tb_history_separate(&u[k], cp->kg, &d)) {
                contact[k] = TB_SEPARATED;
                if (listed) s->pairs.out[k].diss = d;
                else { sp->at[sp->n] = k; sp->diss[sp->n++] = d; }
            }
        }
    }
    return nt;
}

/* The touching pairs touch[0 .. nl-1] into lanes 0 .. nl-1, the rest
 * padded; predicted is a constant at the call sites. */
TB_INLINE void load_lanes(const tb_sim *s, const tb_pair_view *pv, tb_lanes *L,
                          const int64_t *touch, int nl, int predicted)
{
    const tb_pairlist *pl = &s->pairs;
    for (int l = 0; l < nl; l++) {
        int64_t k = touch[l];
        int32_t i = pl->i[k], j = pl->j[k];
        tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
        double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
        tb_pair_in in = tb_pair_inputs(pv, i, j, r, dij, 1, predicted);
        tb_lane_put(L, l, &in, pl->u[k]);
    }
    for (int l = nl; l < TB_LANES; l++) tb_lane_put(L, l, &tb_lane_pad, v3(0.0, 0.0, 0.0));
}

/* [choice] The particles TB_PREFETCH_AHEAD ids beyond a block's last i
 * are asked for before the block. A row's partners lie up to a few
 * hundred ids ahead (the ids follow the drum's axis), and a particle's
 * lines are first needed at whichever earlier row meets it first: an order
 * the hardware's stride prefetchers do not follow, so beyond the caches
 * (drums of 100 000 particles and more) the pass waited on memory. 1024
 * ids is about 200 kB of these arrays, well inside a core's L2. Pair pass
 * at 200 000 particles, 1 thread: ~140 -> ~105 ns per particle
 * (docs/performance.md); no effect on the bits. */
#define TB_PREFETCH_AHEAD 1024

/* The cache lines of bytes a .. b-1 asked for (rw: to be written). */
TB_INLINE void prefetch_bytes(const void *a, const void *b, int rw)
{
    for (const char *c = (const char *)((uintptr_t)a & ~(uintptr_t)63); c < (const char *)b; c += 64) {
        if (rw) __builtin_prefetch(c, 1, 3);
        else __builtin_prefetch(c, 0, 3);
    }
}

/* What the pass reads of particles q0 .. q1-1, and their sums. */
TB_INLINE void prefetch_particles(const tb_sim *s, int64_t q0, int64_t q1)
{
    prefetch_bytes(s->pos + q0, s->pos + q1, 0);
    prefetch_bytes(s->vel + q0, s->vel + q1, 0);
    prefetch_bytes(s->omega + q0, s->omega + q1, 0);
    prefetch_bytes(s->dcontact + q0, s->dcontact + q1, 0);
    prefetch_bytes(s->species + q0, s->species + q1, 0);
    if (s->vel_damp) {
        prefetch_bytes(s->vel_damp + q0, s->vel_damp + q1, 0);
        prefetch_bytes(s->omega_damp + q0, s->omega_damp + q1, 0);
    }
    prefetch_bytes(s->pair_sum + q0, s->pair_sum + q1, 1);
}

/* The entries e0 .. e1-1 (or ks[e0 .. e1-1]) of this pass, block by
 * block. listed, lanes, transverse, history, predicted are constants at
 * each call site, so that the compiler drops what a scene does not need.
 * lanes: the lane kernel (transverse and history on); otherwise the scalar
 * contact, one pair at a time; the same bits. */
TB_INLINE void pass_blocks(tb_sim *s, const tb_contact_params *cp, int64_t e0, int64_t e1,
                           const int64_t *ks, int64_t p1, int listed, int lanes, int transverse,
                           int history, int predicted)
{
    tb_pairlist *pl = &s->pairs;
    tb_pair_view pv = tb_pair_view_of(s);
    int64_t asked = -1;   /* particles asked for up to here (in the share) */
    for (int64_t lo = e0; lo < e1; lo += BLOCK) {
        int64_t hi = lo + BLOCK < e1 ? lo + BLOCK : e1;
        if (!listed) {
            int64_t ahead = pl->i[hi - 1] + TB_PREFETCH_AHEAD < p1 ? pl->i[hi - 1] + TB_PREFETCH_AHEAD : p1;
            if (asked < 0) asked = pl->i[lo] + TB_PREFETCH_AHEAD < ahead ? pl->i[lo] + TB_PREFETCH_AHEAD : ahead;
            if (ahead > asked) prefetch_particles(s, asked, ahead);
            asked = ahead > asked ? ahead : asked;
        }
        int64_t touch[BLOCK];
        separated sp;
        int nt = touching_entries(s, cp, lo, hi, ks, p1, listed, history, touch, &sp);
        if (lanes) {
            tb_lanes L;
            for (int t0 = 0; t0 < nt; t0 += TB_LANES) {
                int nl = nt - t0 < TB_LANES ? nt - t0 : TB_LANES;
                load_lanes(s, &pv, &L, touch + t0, nl, predicted);
                tb_pair_lane_kernel(&L, cp);
                for (int l = 0; l < nl; l++) {
                    int64_t k = touch[t0 + l];
                    if (!listed) add_separated(s, &sp, k);
                    pl->u[k] = tb_lane_u(&L, l);
                    tb_pair_out o;
                    tb_lane_get_out(&L, l, &o);
                    add_touching(s, k, &o, listed);
                }
            }
        } else {
            for (int t = 0; t < nt; t++) {
                int64_t k = touch[t];
                int32_t i = pl->i[k], j = pl->j[k];
                tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
                double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
                tb_pair_in in = tb_pair_inputs(&pv, i, j, r, dij, transverse, predicted);
                tb_pair_out o;
                tb_pair_eval(cp, &in, history ? &pl->u[k] : NULL, transverse, history, 1, &o);
                if (!listed) add_separated(s, &sp, k);
                add_touching(s, k, &o, listed);
            }
        }
        if (!listed) add_separated(s, &sp, INT64_MAX);
    }
}

/* One pass (listed or not) with the constants of the scene. */
#define PASS(LS, LN, T, H, P) pass_blocks(s, cp, e0, e1, ks, p1, LS, LN, T, H, P)
#define PASS_SCENE(LS)                                                   \
    do {                                                                 \
        int pred = s->vel_damp != NULL;                                  \
        if (s->has_history && !s->pairs_scalar) {                        \
            if (pred) PASS(LS, 1, 1, 1, 1); else PASS(LS, 1, 1, 1, 0);   \
        } else if (s->has_history) {                                     \
            if (pred) PASS(LS, 0, 1, 1, 1); else PASS(LS, 0, 1, 1, 0);   \
        } else if (s->has_transverse) {                                  \
            if (pred) PASS(LS, 0, 1, 0, 1); else PASS(LS, 0, 1, 0, 0);   \
        } else {                                                         \
            if (pred) PASS(LS, 0, 0, 0, 1); else PASS(LS, 0, 0, 0, 0);   \
        }                                                                \
    } while (0)

void tb_pair_pass_inside(tb_sim *s, const tb_contact_params *cp, int64_t p0, int64_t p1)
{
    int64_t e0 = s->pairs.istart[p0], e1 = s->pairs.istart[p1];
    const int64_t *ks = NULL;
    PASS_SCENE(0);
}

void tb_pair_pass_listed(tb_sim *s, const tb_contact_params *cp, const int64_t *ks, int64_t n)
{
    int64_t e0 = 0, e1 = n, p1 = 0;
    PASS_SCENE(1);
}
