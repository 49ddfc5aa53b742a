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
    int32_t at[BLOCK];
    double diss[BLOCK];
} separated;

/* The separated pairs of the block at lo that come before entry offset
 * `before` added to their i's sums. */
TB_INLINE void add_separated(tb_sim *s, int64_t lo, separated *sp, int32_t before)
{
    for (; sp->next < sp->n && sp->at[sp->next] < before; sp->next++)
        s->pair_sum[s->pairs.i[lo + sp->at[sp->next]]].diss += sp->diss[sp->next];
}

/* Where a touching pair's results go: into both particles' sums (inside
 * the share) or into its slot (beyond). */
TB_INLINE void add_touching(tb_sim *s, int64_t k, const tb_pair_out *o, int beyond)
{
    tb_pairlist *pl = &s->pairs;
    if (beyond) {
        pl->out[k] = *o;
        return;
    }
    int32_t i = pl->i[k], j = pl->j[k];
    tb_pair_add_to_i(&s->pair_sum[i], 0.5 * s->dcontact[i], o);
    tb_pair_add_to_j(&s->pair_sum[j], 0.5 * s->dcontact[j], o);
}

/* The touching test of the entries lo .. hi-1 that belong to this pass
 * (beyond: j >= p1, else j < p1): their offsets from lo into touch (the
 * count returned), contact[k] for each, and the separation reset of those
 * that came apart holding a history (into sp, or the slot when beyond).
 * Branch-free but for the rare entry whose contact ends. */
TB_INLINE int touching_entries(tb_sim *s, const tb_contact_params *cp, int64_t lo, int64_t hi,
                               int64_t p1, int beyond, int history, int32_t *restrict touch,
                               separated *restrict sp)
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
    for (int64_t k = lo; k < hi; k++) {
        int32_t i = pi[k], j = pj[k];
        if ((j >= p1) != beyond) continue;   /* the other pass's: a tail of i's entries */
        int touching = tb_pair_touching(v3_sub(pos[i], pos[j]), tb_pair_dij(dc[i], dc[j]));
        touch[nt] = (int32_t)(k - lo);
        nt += touching;
        contact[k] = touching ? TB_TOUCH : TB_APART;
        /* the history read and tested for every entry, the two tests
         * combined as integers into one rarely taken branch: GCC turns
         * boolean forms back into a branch on touching or on held, coin
         * flips mispredicted at every other entry */
        uint64_t held = history ? tb_history_held_bits(&u[k]) : 0;
        if (__builtin_expect((held & ((uint64_t)touching - 1)) != 0, 0)) {
            double d = 0.0;
            tb_history_separate(&u[k], cp->kg, &d);
            contact[k] = TB_SEPARATED;
            if (beyond) s->pairs.out[k].diss = d;
            else { sp->at[sp->n] = (int32_t)(k - lo); sp->diss[sp->n++] = d; }
        }
    }
    return nt;
}

/* The touching pairs lo + touch[0 .. nl-1] into lanes 0 .. nl-1, the rest
 * padded; predicted is a constant at the call sites. */
TB_INLINE void load_lanes(const tb_sim *s, const tb_pair_view *pv, tb_lanes *L, int64_t lo,
                          const int32_t *touch, int nl, int predicted)
{
    const tb_pairlist *pl = &s->pairs;
    for (int l = 0; l < nl; l++) {
        int64_t k = lo + touch[l];
        int32_t i = pl->i[k], j = pl->j[k];
        tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
        double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
        tb_pair_in in = tb_pair_inputs(pv, i, j, r, dij, 1, predicted);
        tb_lane_put(L, l, &in, pl->u[k]);
    }
    for (int l = nl; l < TB_LANES; l++) tb_lane_put(L, l, &tb_lane_pad, v3(0.0, 0.0, 0.0));
}

/* The share's entries k0 .. k1-1 of this pass, block by block. lanes,
 * transverse, history, predicted are constants at each call site, so that
 * the compiler drops what a scene does not need. lanes: the lane kernel
 * (transverse and history on); otherwise the scalar contact, one pair at a
 * time; the same bits. */
TB_INLINE void share_blocks(tb_sim *s, const tb_contact_params *cp, int64_t k0, int64_t k1,
                            int64_t p1, int beyond, int lanes, int transverse, int history,
                            int predicted)
{
    tb_pairlist *pl = &s->pairs;
    tb_pair_view pv = tb_pair_view_of(s);
    for (int64_t lo = k0; lo < k1; lo += BLOCK) {
        int64_t hi = lo + BLOCK < k1 ? lo + BLOCK : k1;
        int32_t touch[BLOCK];
        separated sp;
        int nt = touching_entries(s, cp, lo, hi, p1, beyond, history, touch, &sp);
        if (lanes) {
            tb_lanes L;
            for (int t0 = 0; t0 < nt; t0 += TB_LANES) {
                int nl = nt - t0 < TB_LANES ? nt - t0 : TB_LANES;
                load_lanes(s, &pv, &L, lo, touch + t0, nl, predicted);
                tb_pair_lane_kernel(&L, cp);
                for (int l = 0; l < nl; l++) {
                    int64_t k = lo + touch[t0 + l];
                    if (!beyond) add_separated(s, lo, &sp, touch[t0 + l]);
                    pl->u[k] = tb_lane_u(&L, l);
                    tb_pair_out o;
                    tb_lane_get_out(&L, l, &o);
                    add_touching(s, k, &o, beyond);
                }
            }
        } else {
            for (int t = 0; t < nt; t++) {
                int64_t k = lo + touch[t];
                int32_t i = pl->i[k], j = pl->j[k];
                tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
                double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
                tb_pair_in in = tb_pair_inputs(&pv, i, j, r, dij, transverse, predicted);
                tb_pair_out o;
                tb_pair_eval(cp, &in, history ? &pl->u[k] : NULL, transverse, history, 1, &o);
                if (!beyond) add_separated(s, lo, &sp, touch[t]);
                add_touching(s, k, &o, beyond);
            }
        }
        if (!beyond) add_separated(s, lo, &sp, BLOCK);
    }
}

#define SHARE(B, LN, T, H, P) share_blocks(s, cp, k0, k1, p1, B, LN, T, H, P)
#define SHARE_BOTH(LN, T, H, P) \
    do { if (beyond) SHARE(1, LN, T, H, P); else SHARE(0, LN, T, H, P); } while (0)

void tb_pair_pass_share(tb_sim *s, const tb_contact_params *cp, int64_t p0, int64_t p1, int beyond)
{
    const int64_t *is = s->pairs.istart;
    int64_t k0 = is[p0], k1 = is[p1];
    int pred = s->vel_damp != NULL;
    if (s->has_history && !s->pairs_scalar) {
        if (pred) SHARE_BOTH(1, 1, 1, 1); else SHARE_BOTH(1, 1, 1, 0);
    } else if (s->has_history) {
        if (pred) SHARE_BOTH(0, 1, 1, 1); else SHARE_BOTH(0, 1, 1, 0);
    } else if (s->has_transverse) {
        if (pred) SHARE_BOTH(0, 1, 0, 1); else SHARE_BOTH(0, 1, 0, 0);
    } else {
        if (pred) SHARE_BOTH(0, 0, 0, 1); else SHARE_BOTH(0, 0, 0, 0);
    }
}
