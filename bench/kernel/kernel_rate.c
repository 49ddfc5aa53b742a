/* The kernel limit (issue 7): how fast is the pair pass alone on a
 * fixed neighbour list, against the whole force pass and a whole step, on
 * a run's newest checkpoint. Prints nanoseconds per particle for each and
 * the rates as particle-steps per second.
 *   tumbler-kernel-rate RUNDIR [REPEATS [THREADS]]
 * The positions are those of the checkpoint (the kernel and force-pass
 * timings do not move particles; the histories advance, as they would). */
#define _GNU_SOURCE
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "checkpoint.h"
#include "forces.h"
#include "neighbor.h"
#include "pair_contact.h"
#include "pair_pass.h"
#include "scene.h"
#include "sim.h"
#include "verlet.h"

/* On one thread, the process's CPU time: the figures then hold on a
 * machine shared with other work. On several, wall time (CPU time would
 * add the threads up). */
static clockid_t clock_used = CLOCK_MONOTONIC;

static double now(void)
{
    struct timespec t;
    clock_gettime(clock_used, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: tumbler-kernel-rate RUNDIR [REPEATS [THREADS]]\n");
        return 1;
    }
    int reps = argc > 2 ? atoi(argv[2]) : 200;
    int threads = argc > 3 ? atoi(argv[3]) : 1;
    if (reps < 1 || threads < 1) {
        fprintf(stderr, "tumbler-kernel-rate: REPEATS and THREADS must be >= 1\n");
        return 1;
    }
    omp_set_num_threads(threads);
    if (threads == 1) clock_used = CLOCK_PROCESS_CPUTIME_ID;
    char path[4096];
    snprintf(path, sizeof path, "%s/scene.ini", argv[1]);
    tb_scene sc;
    tb_sim s;
    tb_error err;
    if (tb_scene_load(path, &sc, &err) || tb_checkpoint_read_latest(&s, argv[1], &sc, NULL, 0, &err) ||
        tb_verlet_prepare(&s, &err)) {
        fprintf(stderr, "tumbler-kernel-rate: %s\n", err.msg);
        return 2;
    }
    tb_contact_params cp = tb_forces_params(&s);
    double n = (double)s.n;
    int64_t touching = 0;
    tb_forces_compute(&s);
    for (int64_t k = 0; k < s.pairs.n; k++) touching += s.pairs.contact[k] == TB_TOUCH;
    printf("%s: N %lld, list %lld pairs (%.2f per particle), %lld touching (%.2f per particle), "
           "threads %d (%s time), %d repeats\n", argv[1], (long long)s.n, (long long)s.pairs.n,
           (double)s.pairs.n / n, (long long)touching, (double)touching / n, threads,
           threads == 1 ? "CPU" : "wall", reps);

    double t0 = now();
    for (int r = 0; r < reps; r++) {
        /* the pair pass alone: shares of equal particle counts, each
         * with the pairs inside it (the ~1 % between shares, which the
         * force pass adds through their slots, are left out) */
#pragma omp parallel
        {
            int T = omp_get_num_threads(), t = omp_get_thread_num();
            tb_pair_pass_inside(&s, &cp, s.n * t / T, s.n * (t + 1) / T);
        }
    }
    double t_kernel = (now() - t0) / reps;
    /* a force pass expects the sums cleared (its close leaves them so) */
    for (int64_t p = 0; p < s.n; p++) s.pair_sum[p] = tb_pair_sum_zero;

    t0 = now();
    for (int r = 0; r < reps; r++) tb_forces_compute(&s);
    double t_forces = (now() - t0) / reps;

    /* a list build at these positions (the list comes out the same each
     * time); the first, untimed, allocates the second list */
    int64_t builds0 = s.builds;
    int rc = tb_neighbor_build(&s, &err);
    t0 = now();
    for (int r = 0; r < reps && !rc; r++) rc = tb_neighbor_build(&s, &err);
    double t_build = (now() - t0) / reps;
    s.builds = builds0;

    t0 = now();
    for (int r = 0; r < reps && !rc; r++) rc = tb_verlet_step(&s, &err);
    double t_step = (now() - t0) / reps;
    if (rc) {
        fprintf(stderr, "tumbler-kernel-rate: %s\n", err.msg);
        return 4;
    }
    int64_t builds = s.builds;

    printf("pair pass alone (fixed list, inside the shares, summed): %7.1f ns/particle  %.3g particle-steps/s\n",
           1e9 * t_kernel / n, n / t_kernel);
    printf("force pass (pairs, sums, walls): %7.1f ns/particle  %.3g particle-steps/s\n",
           1e9 * t_forces / n, n / t_forces);
    printf("neighbour list build (%d grid%s): %7.1f ns/particle\n", s.ngrids, s.ngrids > 1 ? "s" : "",
           1e9 * t_build / n);
    printf("whole step (with %lld list builds): %7.1f ns/particle  %.3g particle-steps/s\n",
           (long long)builds - 1, 1e9 * t_step / n, n / t_step);
    printf("whole step / kernel alone: %.2f\n", t_step / t_kernel);
    tb_sim_free(&s);
    return 0;
}
