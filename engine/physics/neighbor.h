/* Cell lists and the neighbour (pair) list with a skin. The list is rebuilt
 * when some particle has moved more than skin/2 since the last build; the
 * contact history u_ij is carried across builds by pair identity. */
#ifndef TB_NEIGHBOR_H
#define TB_NEIGHBOR_H

#include "sim.h"

/* Sets up the cell grid for the drum (once per invocation). */
int tb_neighbor_init(tb_sim *s, double skin, tb_error *err);

/* Builds the list from the current positions, keeping the histories of the
 * pairs found in s->pairs (which may hold a table read from a checkpoint). */
int tb_neighbor_build(tb_sim *s, tb_error *err);

/* Largest squared displacement since the last build. */
double tb_neighbor_max_disp2(const tb_sim *s);

#endif
