#include "threads.h"

#include <omp.h>
#include <stdlib.h>

/* A try must beat the count it would replace by this much: the rates of
 * two windows at the same count differ by several percent. */
#define TB_THREADS_GAIN 1.10
/* Below max threads the tries upward come at most this many windows apart,
 * so that a core that comes free is used again within half a minute. */
#define TB_THREADS_MAX_INTERVAL_REDUCED 128
/* A try running below this fraction of its home's rate after this fraction
 * of its window has lost: it ends there. Beside a busy core a try of one
 * thread more runs at a third to a half of the speed, and the rest of the
 * window would cost three times as much again; a try that wins (1.5-2x)
 * stays above the bar even with a list build (a few steps' time) in its
 * first quarter. */
#define TB_THREADS_EARLY_FRACTION 0.25
#define TB_THREADS_EARLY_LOSS 0.7

static void apply(tb_threads *g, int count)
{
    g->current = count;
    omp_set_num_threads(count);
}

void tb_threads_init(tb_threads *g, int max, int adaptive, double window)
{
    g->max = max < 1 ? 1 : max > TB_THREADS_MAX ? TB_THREADS_MAX : max;
    g->current = g->max;
    g->adaptive = adaptive && g->max > 1;
    if (window <= 0.0) {
        const char *env = getenv("TUMBLER_THREAD_WINDOW");
        char *end = NULL;
        double w = env ? strtod(env, &end) : 0.0;
        window = env && end != env && *end == '\0' && w > 0.0 ? w : TB_THREADS_WINDOW;
    }
    g->window = window;
    g->win_seconds = 0.0;
    g->win_steps = 0;
    g->probing = 0;
    g->home = g->max;
    g->home_rate = g->reference = 0.0;
    /* the first try after the first window: an invocation beside a busy
     * core finds out at once (the interval then doubles, as after any try
     * that keeps the count) */
    g->interval = 1;
    g->since_try = 0;
    g->tries_up = 0;
    g->steps_reduced = 0;
    omp_set_num_threads(g->max);
}

/* The end of a window at rate (steps per second) with g->current threads. */
static void decide(tb_threads *g, double rate)
{
    if (g->probing) {
        g->probing = 0;
        g->since_try = 0;
        if (rate > g->home_rate * TB_THREADS_GAIN) {
            /* the try won: it is the new home, watched closely again */
            g->home = g->current;
            g->reference = rate;
            g->interval = TB_THREADS_MIN_INTERVAL;
        } else {
            g->reference = g->home_rate;
            int cap = g->home < g->max ? TB_THREADS_MAX_INTERVAL_REDUCED : TB_THREADS_MAX_INTERVAL;
            g->interval = 2 * g->interval > cap ? cap : 2 * g->interval;
            apply(g, g->home);
        }
        return;
    }
    g->since_try++;
    if (g->reference <= 0.0) g->reference = rate;
    int due = g->since_try >= g->interval;
    /* the rate fell well below what this count gave: the machine changed */
    int dropped = g->since_try >= TB_THREADS_MIN_INTERVAL && rate < 0.8 * g->reference;
    if (!due && !dropped) return;
    int up = g->current < g->max, down = g->current > 1;
    int target = g->current;
    if (up && down) {
        target = g->tries_up ? g->current + 1 : g->current - 1;
        g->tries_up = !g->tries_up;
    } else {
        target = up ? g->current + 1 : g->current - 1;
    }
    g->home = g->current;
    g->home_rate = rate;
    g->probing = 1;
    apply(g, target);
}

void tb_threads_step(tb_threads *g, double seconds)
{
    if (g->current < g->max) g->steps_reduced++;
    if (!g->adaptive) return;
    g->win_seconds += seconds;
    g->win_steps++;
    int lost_early = g->probing && g->win_seconds >= TB_THREADS_EARLY_FRACTION * g->window &&
                     (double)g->win_steps < TB_THREADS_EARLY_LOSS * g->home_rate * g->win_seconds;
    if (g->win_seconds < g->window && !lost_early) return;
    double rate = (double)g->win_steps / g->win_seconds;
    g->win_seconds = 0.0;
    g->win_steps = 0;
    decide(g, rate);
}
