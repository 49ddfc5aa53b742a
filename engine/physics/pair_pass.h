/* The pair pass of one force pass, over one thread's share of the
 * particles (forces.c): for each list entry, the touching test, the
 * contact of the touching pairs (the lane kernel, or the scalar pair
 * contact where the lanes do not apply) and the separation reset of pairs
 * that just came apart. A pair whose two particles are both in the share
 * is added at once to both particles' sums (s->pair_sum); the pairs whose
 * j lies beyond the share (another thread's particle), listed by
 * forces.c, are left in their slots (pairs.out, pairs.contact) for it to
 * add after a barrier. Entries come in list order, (i, j) ascending, so
 * every particle's sums take its partners in id order whatever the
 * shares. */
#ifndef TB_PAIR_PASS_H
#define TB_PAIR_PASS_H

#include "contact.h"
#include "sim.h"

/* The pairs of the share's particles p0 .. p1-1 whose j is in the share
 * too (entries istart[p0] .. istart[p1]-1 with j < p1), summed. */
void tb_pair_pass_inside(tb_sim *s, const tb_contact_params *cp, int64_t p0, int64_t p1);

/* The pairs of the entries ks[0 .. n-1] (ascending), into their slots. */
void tb_pair_pass_listed(tb_sim *s, const tb_contact_params *cp, const int64_t *ks, int64_t n);

#endif
