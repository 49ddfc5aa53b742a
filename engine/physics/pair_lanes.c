#include "pair_lanes.h"

#include <math.h>

/* The pair contact (pair_contact.h's tb_pair_eval, transverse and history
 * on), lane by lane: the very function the scalar path calls, inlined into
 * a loop over the lanes that the compiler runs side by side in vector
 * registers (it has no branches on the data). */
TB_INLINE void lane_loop(tb_lanes *restrict L, const tb_contact_params cp)
{
    for (int l = 0; l < TB_LANES; l++) {
        tb_pair_in in;
        tb_lane_get(L, l, &in);
        tb_vec3 u = tb_lane_u(L, l);
        tb_pair_out o;
        tb_pair_eval(&cp, &in, &u, 1, 1, 1, &o);
        L->ux[l] = u.x; L->uy[l] = u.y; L->uz[l] = u.z;
        tb_lane_put_out(L, l, &o);
    }
}

/* Compiled for the widest vectors the CPU has; the cap reading is a
 * constant in each branch, so no lane branches on it. */
__attribute__((target_clones("avx512f", "avx2", "default")))
static void lane_kernel(tb_lanes *restrict L, double kn, double gamma_n, double kg,
                        double reset2, double dt, int cap_sum)
{
    if (cap_sum) lane_loop(L, (tb_contact_params){kn, gamma_n, kg, reset2, dt, 1});
    else lane_loop(L, (tb_contact_params){kn, gamma_n, kg, reset2, dt, 0});
}

void tb_pair_lane_kernel(tb_lanes *restrict L, const tb_contact_params *cp)
{
    lane_kernel(L, cp->kn, cp->gamma_n, cp->kg, cp->reset2, cp->dt, cp->cap_sum);
}
