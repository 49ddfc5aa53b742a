/* Storage of the pair list (sim.h: tb_pairlist). */
#ifndef TB_PAIRLIST_H
#define TB_PAIRLIST_H

#include "sim.h"

/* Makes room for cap pairs, keeping the first n entries (i, j, u). */
int tb_pairlist_reserve(tb_pairlist *pl, int64_t cap, int with_history);
void tb_pairlist_free(tb_pairlist *pl);

void tb_sim_set_masses(tb_sim *s);

#endif
