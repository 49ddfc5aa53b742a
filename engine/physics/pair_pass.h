/* The pair pass of one force pass, over one thread's share of the
 * particles (forces.c): for each list entry of the share's particles, the
 * touching test, the contact of the touching pairs (the lane kernel, or the
 * scalar pair contact where the lanes do not apply) and the separation
 * reset of pairs that just came apart. A pair whose two particles are both
 * in the share is added at once to both particles' sums (s->pair_sum);
 * a pair whose j lies beyond the share (another thread's particle) is left
 * in its slot (pairs.out, pairs.contact), for forces.c to add after a
 * barrier. Entries come in list order, (i, j) ascending, so every
 * particle's sums take its partners in id order whatever the shares. */
#ifndef TB_PAIR_PASS_H
#define TB_PAIR_PASS_H

#include "contact.h"
#include "sim.h"

/* The share is the particles p0 .. p1-1 (entries istart[p0] ..
 * istart[p1]-1). beyond = 0: the pairs inside the share, summed; 1: those
 * whose j >= p1, into their slots. */
void tb_pair_pass_share(tb_sim *s, const tb_contact_params *cp, int64_t p0, int64_t p1, int beyond);

#endif
