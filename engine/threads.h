/* The thread governor: how many of the requested threads the steps use.
 * On a machine where another process holds a core, T threads that meet at
 * every step's barriers run slower than fewer would (on this 2-core machine
 * 2 threads beside a busy core: 2.5e6 particle-steps/s against 4.0e6 on
 * one). A step's result does not depend on the thread count (every pass
 * writes each particle's or pair's result by itself and sums in a fixed
 * order), so the count may change between any two steps: the governor
 * measures the steps' rate over windows of TB_THREADS_WINDOW seconds of
 * stepping and now and then tries a neighbouring count for one window
 * (a quarter of one when it is clearly losing, threads.c), keeping the
 * faster. On a quiet machine the tries back off (after a confirmed count
 * the interval doubles, up to TB_THREADS_MAX_INTERVAL windows) so that they
 * cost a fraction of a percent; a drop of the rate below 80 % of the count's
 * reference brings the next try forward. */
#ifndef TB_THREADS_H
#define TB_THREADS_H

#include <stdint.h>

#define TB_THREADS_MAX 256
/* windows of an eighth of a second of stepping: long enough to see the
 * factor of 1.5-2 between counts through the list builds' noise (run A:
 * ~60 steps, 3 builds, as many as a quarter second held before the step
 * became twice as fast), short enough that a try that loses costs little
 * (docs/performance.md, "Threads beside a busy core") */
#define TB_THREADS_WINDOW 0.125
#define TB_THREADS_MIN_INTERVAL 4
#define TB_THREADS_MAX_INTERVAL 1024

typedef struct tb_threads {
    int max;              /* the request (--threads, or OpenMP's default) */
    int current;          /* what the next steps use */
    int adaptive;         /* 0: always max (--fixed-threads) */
    double window;        /* seconds of stepping per measurement */
    /* the window under way */
    double win_seconds;
    int64_t win_steps;
    /* the decision */
    int probing;          /* this window tries `current` instead of `home` */
    int home;             /* the count to return to after a try */
    double home_rate;     /* its rate in the window before the try */
    double reference;     /* home's rate when last confirmed (0: none yet) */
    int interval;         /* windows between tries */
    int since_try;        /* windows since the last try */
    int tries_up;         /* alternate between trying more and fewer */
    /* for the closing record */
    int64_t steps_reduced;    /* steps run with fewer than max threads */
} tb_threads;

/* max >= 1; window <= 0 picks the default (TB_THREADS_WINDOW, or
 * TUMBLER_THREAD_WINDOW seconds from the environment: the tests make it
 * tiny, to switch often). */
void tb_threads_init(tb_threads *g, int max, int adaptive, double window);

/* After each step that took `seconds` of wall time: counts it and, at the
 * end of a window, decides the next count (applied with
 * omp_set_num_threads). */
void tb_threads_step(tb_threads *g, double seconds);

#endif
