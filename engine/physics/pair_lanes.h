/* The lane kernel: TB_LANES touching pairs of the pair pass (pair_pass.c)
 * side by side, one array per component of each input and result, so that
 * the compiler runs the lanes in vector registers (AVX-512, AVX2 or SSE2,
 * chosen at load time). It computes exactly what the scalar path's
 * tb_pair_eval computes (pair_contact.h), bit for bit
 * (tests/test_pair_lanes.c), only several pairs at a time. Used for scenes
 * with the transverse history (every paper scene). */
#ifndef TB_PAIR_LANES_H
#define TB_PAIR_LANES_H

#include "contact.h"
#include "pair_contact.h"

#define TB_LANES 8

#define TB_LANE_ARRAYS_V3(q) double q##x[TB_LANES], q##y[TB_LANES], q##z[TB_LANES];
#define TB_LANE_ARRAYS_S(q) double q[TB_LANES];
typedef struct tb_lanes {
    TB_PAIR_IN_FIELDS(TB_LANE_ARRAYS_V3, TB_LANE_ARRAYS_S)
    TB_LANE_ARRAYS_V3(u)                                /* history in, then out */
    TB_PAIR_OUT_FIELDS(TB_LANE_ARRAYS_V3, TB_LANE_ARRAYS_S)   /* results: a pair slot */
} tb_lanes;

/* Lane l of L to and from a struct x (a tb_pair_in, a tb_pair_out). */
#define TB_LANE_PUT_V3(q) L->q##x[l] = x->q.x; L->q##y[l] = x->q.y; L->q##z[l] = x->q.z;
#define TB_LANE_PUT_S(q) L->q[l] = x->q;
#define TB_LANE_GET_V3(q) x->q = v3(L->q##x[l], L->q##y[l], L->q##z[l]);
#define TB_LANE_GET_S(q) x->q = L->q[l];

TB_INLINE void tb_lane_put(tb_lanes *L, int l, const tb_pair_in *x, tb_vec3 u)
{
    TB_PAIR_IN_FIELDS(TB_LANE_PUT_V3, TB_LANE_PUT_S)
    L->ux[l] = u.x; L->uy[l] = u.y; L->uz[l] = u.z;
}

TB_INLINE void tb_lane_get(const tb_lanes *L, int l, tb_pair_in *x) { TB_PAIR_IN_FIELDS(TB_LANE_GET_V3, TB_LANE_GET_S) }
TB_INLINE void tb_lane_put_out(tb_lanes *L, int l, const tb_pair_out *x) { TB_PAIR_OUT_FIELDS(TB_LANE_PUT_V3, TB_LANE_PUT_S) }
TB_INLINE void tb_lane_get_out(const tb_lanes *L, int l, tb_pair_out *x) { TB_PAIR_OUT_FIELDS(TB_LANE_GET_V3, TB_LANE_GET_S) }
TB_INLINE tb_vec3 tb_lane_u(const tb_lanes *L, int l) { return v3(L->ux[l], L->uy[l], L->uz[l]); }

/* The contacts of all TB_LANES lanes (transverse and history on), each
 * lane's history stepped in place; an unused lane must hold a harmless
 * contact (tb_lane_pad). */
void tb_pair_lane_kernel(tb_lanes *restrict L, const tb_contact_params *cp);

/* An unused lane: finite, not at zero distance; its results are dropped. */
static const tb_pair_in tb_lane_pad = {{1.0, 0.0, 0.0}, 1.5, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0},
                                       0.0, 0.0};

#endif
