/* xoshiro256** (Blackman & Vigna), seeded by splitmix64 from the scene's
 * seed: a portable generator, so a seed means the same run on any machine.
 * Its four words live in tb_sim.rng and in the checkpoint. */
#ifndef TB_RNG_H
#define TB_RNG_H

#include <stdint.h>

void tb_rng_seed(uint64_t state[4], uint64_t seed);
uint64_t tb_rng_next(uint64_t state[4]);
/* uniform in [0, 1), 53 random bits */
double tb_rng_uniform(uint64_t state[4]);

#endif
