/* One invocation's worth of steps, with the energy balance and the cost
 * that the closing line reports. */
#ifndef TB_ADVANCE_H
#define TB_ADVANCE_H

#include <signal.h>
#include <stdio.h>

#include "sim.h"

/* Writes an intermediate checkpoint (and whatever must precede it). */
typedef int (*tb_checkpoint_fn)(tb_sim *s, void *ctx, tb_error *err);
/* Called after every step (the state after it): takes whatever samples are
 * due (tb_output_sample). */
typedef int (*tb_sample_fn)(tb_sim *s, void *ctx, tb_error *err);

typedef struct tb_advance_opts {
    int64_t to_step;
    double max_wall;              /* stop early after this many seconds (0: no limit) */
    double write_margin;          /* seconds kept free before max_wall for the last write */
    double checkpoint_every;      /* wall seconds between intermediate checkpoints (0: none) */
    volatile sig_atomic_t *stop;  /* set asynchronously (signals): stop after this step */
    tb_checkpoint_fn checkpoint;  /* for intermediate checkpoints (NULL: none) */
    void *ctx;
    /* progress: called every progress_every wall seconds with the seconds
     * since the start (NULL: none) */
    void (*progress)(const tb_sim *s, double elapsed, int64_t step0, int64_t to_step, void *ctx);
    double progress_every;
    void *progress_ctx;
    tb_sample_fn sample;          /* after every step (NULL: nothing recorded) */
    void *sample_ctx;
    int threads;                  /* at most this many (0: OpenMP's default) */
    int threads_fixed;            /* 1: always that many (threads.h: otherwise
                                     fewer while that is faster) */
} tb_advance_opts;

enum { TB_STOP_NONE = 0, TB_STOP_SIGNAL = 1, TB_STOP_WALL = 2 };

typedef struct tb_advance_report {
    int64_t step0, step1;
    double wall_seconds;
    double particle_steps_per_second;
    double max_overlap;          /* largest overlap / d_ij seen in this invocation's steps */
    tb_energy e0, e1;
    double work_wall, work_growth, dissipated;
    double residual;             /* (dE - W + D) / scale */
    double scale;                /* N m_mean g D */
    int threads;                 /* the most threads a step ran with */
    int64_t steps_fewer_threads; /* steps run with fewer (threads.h: a busy core) */
    int64_t builds;
    int stopped;                 /* TB_STOP_*: why it ended before to_step */
    double write_seconds;        /* of wall_seconds: writing output and checkpoints */
    int writes;                  /* checkpoints written (each with its segment) */
    int intermediate_checkpoints;
} tb_advance_report;

/* Advances s (prepared with tb_verlet_prepare) towards opts->to_step, one
 * whole step at a time, stopping early (rep->stopped) on *opts->stop or at
 * max_wall. On a failure s holds the state of the failing step: never
 * checkpoint it. */
int tb_advance(tb_sim *s, const tb_advance_opts *opts, tb_advance_report *rep, tb_error *err);

/* The options that just run to a step. */
tb_advance_opts tb_advance_to(int64_t to_step);

/* The closing line: cost and quality of the invocation. */
void tb_advance_print(const tb_advance_report *rep, FILE *out);

#endif
