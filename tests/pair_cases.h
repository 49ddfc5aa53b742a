/* The oblique collisions of unequal, spinning spheres that the pair tests
 * share: a case names the friction, the diameters, the impact direction and
 * the initial spins; case_system sets up the reference system for it. */
#ifndef TB_PAIR_CASES_H
#define TB_PAIR_CASES_H

#include "ref_engine.h"

typedef struct pair_case {
    const char *name;
    double gs, mu, kg;
    double di, dj;          /* diameters: i the bigger */
    double alpha, beta;     /* impact direction: angle from the approach axis, and its azimuth */
    rv wi, wj;              /* initial spins */
    int caps;               /* 1: caps must bind in most contact steps, 0: in almost none, -1: either */
    int resets;             /* minimum number of |u| > 0.1 resets within the contact */
} pair_case;

/* Sets up S for case c: i and j a gap of 0.03 apart along the direction at
 * alpha from x, approaching along x at 1 with zero total momentum, in a
 * 40 x 40 drum at rest without gravity (no boundary touches). */
static inline void case_system(ref_sys *S, const pair_case *c, int predicted)
{
    memset(S, 0, sizeof *S);
    S->kn = 1000.0;
    S->gamma_n = 5.0;
    S->kg = c->kg;
    S->reset = 0.1;
    S->R = 20.0;
    S->L = 40.0;
    S->predicted = predicted;
    S->wall_rough = 1;
    S->n = 2;
    for (int p = 0; p < 2; p++)
        for (int q = 0; q < 2; q++) {
            S->gamma_s[p][q] = c->gs;
            S->mu[p][q] = c->mu;
        }
    double mi = c->di * c->di * c->di, mj = c->dj * c->dj * c->dj, M = mi + mj;
    double dij = 0.5 * (c->di + c->dj), sep = dij + 0.03;
    rv e = rv_make(cos(c->alpha), sin(c->alpha) * cos(c->beta), sin(c->alpha) * sin(c->beta));
    rv centre = rv_make(0.3, -0.2, 20.0);
    /* j sits along e from i; i moves towards it along +x */
    rv ri = rv_minus(centre, rv_times(sep * mj / M, e)), rj = rv_plus(centre, rv_times(sep * mi / M, e));
    ref_set_particle(S, 0, c->di, ri, rv_make(mj / M, 0.0, 0.0), c->wi);
    ref_set_particle(S, 1, c->dj, rj, rv_make(-mi / M, 0.0, 0.0), c->wj);
    /* the time step: t_c / 35 for this pair (the default is t_c / 30) */
    double meff = mi * mj / M, beta_n = S->gamma_n / (2.0 * meff);
    S->dt = M_PI / sqrt(S->kn / meff - beta_n * beta_n) / 35.0;
}

#endif
