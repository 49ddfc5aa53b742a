/* The force pass of one step: every pair once (Eq. 1, Eq. 2, history, in
 * pair_pass.c), each particle's pair forces summed in partner-id order as
 * they come, then its boundaries and gravity. Leaves force/torque for the
 * second half-kick and adds this step's dissipated energy and boundary
 * work to the sim's accumulators. */
#ifndef TB_FORCES_H
#define TB_FORCES_H

#include "contact.h"
#include "sim.h"

tb_contact_params tb_forces_params(const tb_sim *s);
void tb_forces_compute(tb_sim *s);

/* What an integrator does with a share's particles once their forces are
 * final (p0 .. p1-1, a chunk of thread t's share, called for each chunk
 * in order), inside the force pass's parallel region: Verlet's closing
 * half kick, in cache, without a pass of its own. */
typedef void (*tb_share_fn)(tb_sim *s, int t, int64_t p0, int64_t p1, void *ctx);

/* tb_forces_compute, then fn on each chunk of each share (NULL: none). */
void tb_forces_compute_then(tb_sim *s, tb_share_fn fn, void *ctx);

/* Deterministic sum: fixed blocks of TB_DET_BLOCK, each summed in order,
 * the block sums in order, whatever the thread count. */
#define TB_DET_BLOCK 4096
static inline int64_t tb_det_blocks(int64_t n) { return (n + TB_DET_BLOCK - 1) / TB_DET_BLOCK; }
double tb_det_sum(const double *x, int64_t n);

#endif
