/* One invocation's worth of steps, with the energy balance and the cost
 * that the closing line reports. */
#ifndef TB_ADVANCE_H
#define TB_ADVANCE_H

#include <stdio.h>

#include "sim.h"

typedef struct tb_advance_report {
    int64_t step0, step1;
    double wall_seconds;
    double particle_steps_per_second;
    double max_overlap;          /* largest overlap / d_ij seen */
    tb_energy e0, e1;
    double work_wall, work_growth, dissipated;
    double residual;             /* (dE - W + D) / scale */
    double scale;                /* N m_mean g D */
    int threads;
    int64_t builds;
} tb_advance_report;

/* Advances s (prepared with tb_verlet_prepare) to step `to_step`. On a
 * failure s holds the state of the failing step: never checkpoint it. */
int tb_advance(tb_sim *s, int64_t to_step, tb_advance_report *rep, tb_error *err);

/* The closing line: cost and quality of the invocation. */
void tb_advance_print(const tb_advance_report *rep, FILE *out);

#endif
