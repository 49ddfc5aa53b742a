#include "pair_lanes.h"

#include <math.h>

#include "pair_contact.h"

/* Entries per block: the list is cut into blocks whatever the threads; a
 * block's touching pairs go through the lane kernel TB_LANES at a time. */
#define BLOCK 256
#define TB_LANES 8

/* TB_LANES contacts, one array per component of each input
 * (pair_contact.h's TB_PAIR_IN_FIELDS) and of each result, so that the
 * compiler can run the lanes side by side in vector registers. */
#define LANE_ARRAYS_V3(q) double q##x[TB_LANES], q##y[TB_LANES], q##z[TB_LANES];
#define LANE_ARRAYS_S(q) double q[TB_LANES];
typedef struct lanes {
    TB_PAIR_IN_FIELDS(LANE_ARRAYS_V3, LANE_ARRAYS_S)
    LANE_ARRAYS_V3(u)                          /* history in, then out */
    TB_PAIR_OUT_FIELDS(LANE_ARRAYS_V3, LANE_ARRAYS_S)   /* results: the pair slot */
} lanes;

/* Lane l of L to and from a struct x (a tb_pair_in, a tb_pair_out). */
#define LANE_PUT_V3(q) L->q##x[l] = x->q.x; L->q##y[l] = x->q.y; L->q##z[l] = x->q.z;
#define LANE_PUT_S(q) L->q[l] = x->q;
#define LANE_GET_V3(q) x->q = v3(L->q##x[l], L->q##y[l], L->q##z[l]);
#define LANE_GET_S(q) x->q = L->q[l];

TB_INLINE void lane_put(lanes *L, int l, const tb_pair_in *x, tb_vec3 u)
{
    TB_PAIR_IN_FIELDS(LANE_PUT_V3, LANE_PUT_S)
    L->ux[l] = u.x; L->uy[l] = u.y; L->uz[l] = u.z;
}

TB_INLINE void lane_get(const lanes *L, int l, tb_pair_in *x) { TB_PAIR_IN_FIELDS(LANE_GET_V3, LANE_GET_S) }
TB_INLINE void lane_put_out(lanes *L, int l, const tb_pair_out *x) { TB_PAIR_OUT_FIELDS(LANE_PUT_V3, LANE_PUT_S) }
TB_INLINE void lane_get_out(const lanes *L, int l, tb_pair_out *x) { TB_PAIR_OUT_FIELDS(LANE_GET_V3, LANE_GET_S) }

/* The pair contact (pair_contact.h's tb_pair_eval, transverse and history
 * on), lane by lane: the very function the scalar path (forces.c) calls,
 * inlined into a loop over the lanes that the compiler runs side by side
 * in vector registers (it has no branches on the data). Compiled for the
 * widest vectors the CPU has. */
TB_INLINE void lane_loop(lanes *restrict L, const tb_contact_params cp)
{
    for (int l = 0; l < TB_LANES; l++) {
        tb_pair_in in;
        lane_get(L, l, &in);
        tb_vec3 u = v3(L->ux[l], L->uy[l], L->uz[l]);
        tb_pair_out o;
        tb_pair_eval(&cp, &in, &u, 1, 1, 1, &o);
        L->ux[l] = u.x; L->uy[l] = u.y; L->uz[l] = u.z;
        lane_put_out(L, l, &o);
    }
}

/* The cap reading is a constant in each clone, so no lane branches on it. */
__attribute__((target_clones("avx512f", "avx2", "default")))
static void lane_kernel(lanes *restrict L, double kn, double gamma_n, double kg,
                        double reset2, double dt, int cap_sum)
{
    if (cap_sum) lane_loop(L, (tb_contact_params){kn, gamma_n, kg, reset2, dt, 1});
    else lane_loop(L, (tb_contact_params){kn, gamma_n, kg, reset2, dt, 0});
}

/* An unused lane: a harmless contact (finite, not at zero distance) whose
 * results are dropped. */
static const tb_pair_in pad_in = {{1.0, 0.0, 0.0}, 1.5, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0},
                                  0.0, 0.0};

static inline void store_lane(tb_pairlist *pl, const lanes *L, int l, int64_t k)
{
    pl->u[k] = v3(L->ux[l], L->uy[l], L->uz[l]);
    lane_get_out(L, l, &pl->out[k]);
    pl->contact[k] = TB_TOUCH;
}

/* Loads the touching pairs lo + touch[0 .. nl-1] into lanes 0 .. nl-1 and
 * pads the rest; predicted is a constant at the call sites. */
TB_INLINE void load_lanes(const tb_sim *s, lanes *L, int64_t lo, const int32_t *touch, int nl,
                          int predicted)
{
    const tb_pairlist *pl = &s->pairs;
    tb_pair_view pv = tb_pair_view_of(s);
    for (int l = 0; l < nl; l++) {
        int64_t k = lo + touch[l];
        int32_t i = pl->i[k], j = pl->j[k];
        tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
        double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
        tb_pair_in in = tb_pair_inputs(&pv, i, j, r, dij, 1, predicted);
        lane_put(L, l, &in, pl->u[k]);
    }
    for (int l = nl; l < TB_LANES; l++) lane_put(L, l, &pad_in, v3(0.0, 0.0, 0.0));
}

/* Called inside the force pass's parallel region. */
void tb_pair_lanes_pass(tb_sim *s, const tb_contact_params *cp)
{
    tb_pairlist *pl = &s->pairs;
    int64_t m = pl->n, nblocks = (m + BLOCK - 1) / BLOCK;
    int predicted = s->vel_damp != NULL;
#pragma omp for schedule(static)
    for (int64_t b = 0; b < nblocks; b++) {
        int64_t lo = b * BLOCK, hi = lo + BLOCK < m ? lo + BLOCK : m;
        int32_t touch[BLOCK];
        int nt = 0;
        /* apart or touching: the same test as pair_force; branch-free but
         * for the rare step at which a contact ends */
        for (int64_t k = lo; k < hi; k++) {
            int32_t i = pl->i[k], j = pl->j[k];
            int touching = tb_pair_touching(v3_sub(s->pos[i], s->pos[j]),
                                            tb_pair_dij(s->dcontact[i], s->dcontact[j]));
            touch[nt] = (int32_t)(k - lo);
            nt += touching;
            pl->contact[k] = touching ? TB_TOUCH : TB_APART;
            if (!touching && tb_history_held(pl->u[k])) tb_pair_separate(pl, k, cp->kg);
        }
        lanes L;
        for (int t0 = 0; t0 < nt; t0 += TB_LANES) {
            int nl = nt - t0 < TB_LANES ? nt - t0 : TB_LANES;
            if (predicted) load_lanes(s, &L, lo, touch + t0, nl, 1);
            else load_lanes(s, &L, lo, touch + t0, nl, 0);
            lane_kernel(&L, cp->kn, cp->gamma_n, cp->kg, cp->reset2, cp->dt, cp->cap_sum);
            for (int l = 0; l < nl; l++) store_lane(pl, &L, l, lo + touch[t0 + l]);
        }
    }
}
