/* The pair pass for scenes with the transverse history (every paper scene):
 * the touching pairs of each block of the list go through a lane kernel
 * that the compiler vectorises (AVX-512, AVX2 or SSE2, chosen at load
 * time). It computes exactly what forces.c's scalar pair_force computes,
 * bit for bit (tests/test_pair_lanes.c), only several pairs at a time. */
#ifndef TB_PAIR_LANES_H
#define TB_PAIR_LANES_H

#include "contact.h"
#include "sim.h"

/* Inside an OpenMP parallel region (a worksharing loop over the list). */
void tb_pair_lanes_pass(tb_sim *s, const tb_contact_params *cp);

#endif
