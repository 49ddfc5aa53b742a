/* The state hash: XXH3-128 over every array and scalar that decides the
 * future of a run, in a canonical order (docs/checkpoint.md). Two runs with
 * the same hash continue identically. */
#ifndef TB_STATE_HASH_H
#define TB_STATE_HASH_H

#include "sim.h"

void tb_state_hash(const tb_sim *s, char hex[33]);

#endif
