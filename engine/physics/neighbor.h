/* Cell lists and the neighbour (pair) list with a skin. The list is rebuilt
 * when some particle has moved more than skin/2 since the last build; the
 * contact history u_ij is carried across builds by pair identity. */
#ifndef TB_NEIGHBOR_H
#define TB_NEIGHBOR_H

#include <math.h>

#include "sim.h"

/* Sets up the cell grid for the drum (once per invocation). */
int tb_neighbor_init(tb_sim *s, double skin, tb_error *err);

/* Builds the list from the current positions, keeping the histories of the
 * pairs found in s->pairs (which may hold a table read from a checkpoint). */
int tb_neighbor_build(tb_sim *s, tb_error *err);

/* p's squared displacement since the last build; a NaN position gives
 * infinity (it forces a rebuild, and the guard's check, rather than hiding). */
static inline double tb_neighbor_disp2(const tb_sim *s, int64_t p)
{
    double dx = s->pos[p].x - s->pos_at_build[p].x, dy = s->pos[p].y - s->pos_at_build[p].y,
           dz = s->pos[p].z - s->pos_at_build[p].z;
    double d2 = dx * dx + dy * dy + dz * dz;
    return d2 != d2 ? INFINITY : d2;
}

/* Largest squared displacement since the last build. */
double tb_neighbor_max_disp2(const tb_sim *s);

#endif
