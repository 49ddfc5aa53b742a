#include "advance.h"

#include <omp.h>
#include <time.h>

#include "arkode.h"
#include "energy.h"
#include "threads.h"
#include "verlet.h"

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}


tb_advance_opts tb_advance_to(int64_t to_step)
{
    tb_advance_opts o = {to_step, 0.0, 0.0, 0.0, NULL, NULL, NULL, NULL, 0.0, NULL, NULL, NULL, 0, 0};
    return o;
}

int tb_advance(tb_sim *s, const tb_advance_opts *opts, tb_advance_report *rep, tb_error *err)
{
    double t0 = now_seconds();
    double last_checkpoint = t0, last_progress = t0;
    rep->step0 = s->step;
    rep->stopped = TB_STOP_NONE;
    rep->intermediate_checkpoints = 0;
    rep->e0 = tb_energy_compute(s);
    double w0 = s->work_wall, g0 = s->work_growth, d0 = s->dissipated;
    /* s->max_overlap belongs to the output's per-revolution series (it resets
     * it at each sample); the invocation keeps its own maximum */
    double max_overlap = 0.0;
    int64_t builds0 = s->builds;
    int rc = TB_OK;
    /* [run] integrator = arkode: the reference integrator, created for this
     * invocation from the state (its step-size history is not checkpointed) */
    tb_arkode *ark = NULL;
    if (s->scene.integrator == TB_INTEGRATOR_ARKODE && s->step < opts->to_step) {
        tb_arkode_opts ao = tb_arkode_scene_opts(&s->scene);
        rc = tb_arkode_create(&ark, s, &ao, err);
    }
    tb_threads gov;
    tb_threads_init(&gov, opts->threads > 0 ? opts->threads : omp_get_max_threads(),
                    !opts->threads_fixed, 0.0);
    int threads_seen = 0;
    while (!rc && s->step < opts->to_step) {
        double ts = now_seconds();
        rc = ark ? tb_arkode_step(ark, s, err) : tb_verlet_step(s, err);
        if (rc) break;
        if (s->nthreads_used > threads_seen) threads_seen = s->nthreads_used;
        tb_threads_step(&gov, now_seconds() - ts);
        if (s->step_overlap > max_overlap) max_overlap = s->step_overlap;
        if (opts->sample && (rc = opts->sample(s, opts->sample_ctx, err))) break;
        if (opts->stop && *opts->stop) {
            rep->stopped = TB_STOP_SIGNAL;
            break;
        }
        if (opts->max_wall > 0.0 || opts->checkpoint_every > 0.0 || opts->progress) {
            double t = now_seconds();
            if (opts->progress && t - last_progress >= opts->progress_every) {
                opts->progress(s, t - t0, rep->step0, opts->to_step, opts->progress_ctx);
                last_progress = t;
            }
            if (opts->max_wall > 0.0 && t - t0 >= opts->max_wall - opts->write_margin) {
                rep->stopped = TB_STOP_WALL;
                break;
            }
            if (opts->checkpoint && opts->checkpoint_every > 0.0 &&
                t - last_checkpoint >= opts->checkpoint_every && s->step < opts->to_step) {
                rc = opts->checkpoint(s, opts->ctx, err);
                if (rc) break;
                rep->intermediate_checkpoints++;
                last_checkpoint = now_seconds();
            }
        }
    }
    tb_arkode_free(ark);
    rep->step1 = s->step;
    rep->e1 = tb_energy_compute(s);
    rep->wall_seconds = now_seconds() - t0;
    double steps = (double)(rep->step1 - rep->step0);
    rep->particle_steps_per_second =
        rep->wall_seconds > 0.0 ? steps * (double)s->n / rep->wall_seconds : 0.0;
    rep->max_overlap = max_overlap;
    rep->work_wall = s->work_wall - w0;
    rep->work_growth = s->work_growth - g0;
    rep->dissipated = s->dissipated - d0;
    rep->scale = tb_energy_scale(s);
    rep->residual = tb_energy_residual(tb_energy_total(rep->e1) - tb_energy_total(rep->e0),
                                       rep->work_wall, rep->work_growth, rep->dissipated, rep->scale);
    rep->threads = threads_seen > 0 ? threads_seen : s->nthreads_used;
    rep->steps_fewer_threads = gov.steps_reduced;
    rep->builds = s->builds - builds0;
    return rc;
}

void tb_advance_print(const tb_advance_report *rep, FILE *out)
{
    fprintf(out,
            "done: steps %lld..%lld, wall %.3f s (writing %.3f s, %.1f%%, %d checkpoints), "
            "%.4g particle-steps/s, threads %d, "
            "max overlap %.4g d, energy residual %.3e (dE %.6g, wall work %.6g, dissipated "
            "%.6g, growth %.6g; scale N m g D = %.6g), list builds %lld",
            (long long)rep->step0, (long long)rep->step1, rep->wall_seconds, rep->write_seconds,
            rep->wall_seconds > 0.0 ? 100.0 * rep->write_seconds / rep->wall_seconds : 0.0,
            rep->writes, rep->particle_steps_per_second, rep->threads, rep->max_overlap, rep->residual,
            (rep->e1.kinetic + rep->e1.rotational + rep->e1.potential + rep->e1.elastic) -
                (rep->e0.kinetic + rep->e0.rotational + rep->e0.potential + rep->e0.elastic),
            rep->work_wall, rep->dissipated, rep->work_growth, rep->scale,
            (long long)rep->builds);
    /* threads.h: the governor ran some steps on fewer threads (a busy core) */
    if (rep->steps_fewer_threads > 0 && rep->step1 > rep->step0)
        fprintf(out, ", fewer threads on %.1f%% of the steps",
                100.0 * (double)rep->steps_fewer_threads / (double)(rep->step1 - rep->step0));
    fputc('\n', out);
}
