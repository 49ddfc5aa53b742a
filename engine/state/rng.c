/* xoshiro256** 1.0 (D. Blackman and S. Vigna, 2018), seeded by splitmix64:
 * integer arithmetic only, so a seed gives the same stream on every machine.
 * Reference vectors are checked in tests/test_fill.c. */
#include "rng.h"

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

/* splitmix64 (S. Vigna): one step of a Weyl sequence through a mixer. Its
 * four successive outputs fill the state; they are never all zero. */
static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

void tb_rng_seed(uint64_t state[4], uint64_t seed)
{
    uint64_t x = seed;
    for (int k = 0; k < 4; k++) state[k] = splitmix64(&x);
}

uint64_t tb_rng_next(uint64_t s[4])
{
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double tb_rng_uniform(uint64_t state[4])
{
    /* the top 53 bits, exactly representable: k / 2^53 */
    return (double)(tb_rng_next(state) >> 11) * 0x1.0p-53;
}
