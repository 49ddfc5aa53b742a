/* The thread governor (engine/threads.c) against a model machine, in
 * simulated time (no clock is read): a step takes 1 ms on one thread and
 * 0.55 ms on two when the machine is idle; with another process holding
 * one core, two threads take 2.5 ms a step (the thread that shares its core
 * waits at every barrier), one thread still 1 ms. Every 20th step also
 * builds the neighbour list, four steps' time more. What the governor must
 * give, counted in steps done against a fixed thread count on the same
 * model: beside the busy core at least 99.3 % of one thread's steps; on an
 * idle machine at least 98 % of two threads'; a core that comes free is
 * used again within half a minute. */
#include <stdio.h>

#include "check.h"
#include "threads.h"

/* One step's seconds with `threads` threads; busy: a core is taken. */
static double step_seconds(int threads, int busy, int64_t step)
{
    double t = threads == 1 ? 1e-3 : busy ? 2.5e-3 : 0.55e-3;
    return step % 20 == 0 ? 5.0 * t : t;
}

/* Steps done in `seconds` of simulated time, requested 2 threads,
 * governed (or fixed at `fixed` threads when > 0); the machine is busy
 * until busy_until seconds. *at_end: the count at the end; *back: when the
 * governor was at 2 threads again after busy_until (-1: never). */
static int64_t run(double seconds, double busy_until, int fixed, int *at_end, double *back)
{
    tb_threads g;
    tb_threads_init(&g, fixed > 0 ? fixed : 2, fixed == 0, 0.125);
    double now = 0.0;
    int64_t steps = 0;
    *back = -1.0;
    while (now < seconds) {
        int busy = now < busy_until;
        double dt = step_seconds(g.current, busy, steps);
        now += dt;
        steps++;
        tb_threads_step(&g, dt);
        if (!busy && g.current == 2 && *back < 0.0) *back = now;
    }
    *at_end = g.current;
    return steps;
}

int main(void)
{
    int end;
    double back;
    /* beside a busy core for a minute: one thread's pace, the tries upward
     * cheap */
    int64_t one = run(60.0, 1e9, 1, &end, &back);
    int64_t gov = run(60.0, 1e9, 0, &end, &back);
    printf("busy core, 60 s: governed %lld steps, 1 thread %lld (%.4f)\n", (long long)gov,
           (long long)one, (double)gov / (double)one);
    CHECK(end == 1, "beside a busy core the governor must settle on 1 thread (has %d)", end);
    CHECK((double)gov >= 0.993 * (double)one, "governed %lld steps against 1 thread's %lld",
          (long long)gov, (long long)one);

    /* an idle machine: two threads, the tries downward cheap */
    int64_t two = run(60.0, 0.0, 2, &end, &back);
    gov = run(60.0, 0.0, 0, &end, &back);
    printf("idle, 60 s: governed %lld steps, 2 threads %lld (%.4f)\n", (long long)gov,
           (long long)two, (double)gov / (double)two);
    CHECK(end == 2, "on an idle machine the governor must keep 2 threads (has %d)", end);
    CHECK((double)gov >= 0.98 * (double)two, "governed %lld steps against 2 threads' %lld",
          (long long)gov, (long long)two);

    /* busy for 5 minutes (the tries upward at their longest interval),
     * then idle: 2 threads again within half a minute */
    run(360.0, 300.0, 0, &end, &back);
    printf("core freed at 300 s: 2 threads again at %.1f s\n", back);
    CHECK(end == 2 && back >= 300.0 && back <= 330.0,
          "a core freed at 300 s must be used by 330 s (at %.1f s; %d threads at the end)", back, end);
    return check_report("test_threads");
}
