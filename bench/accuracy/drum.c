/* Problems 3 and 4 of the study: a small drum (bench/accuracy/drum.scene),
 * settled for one revolution with the production settings and checkpointed;
 * every method restarts from that checkpoint. Short horizon: positions after
 * HORIZON_TC collision times against a tight ARKODE reference. Long window: the
 * statistics the science uses and the energy-balance residual per
 * revolution, for Verlet over dt. */
#include <arkode/arkode_erkstep.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "checkpoint.h"
#include "energy.h"
#include "fill.h"
#include "scene.h"
#include "study.h"
#include "verlet.h"

#define HORIZON_TC 8       /* the short horizon in collision times: 8 F steps at dt = t_c/F */
#define SAMPLE_EVERY 0.25  /* time units between samples of the statistics */
#define BLOCKS 8           /* for the statistical error of the means */

static int settle(const char *scene_path, const char *scratch, tb_scene *sc, tb_error *err)
{
    int rc = tb_scene_load(scene_path, sc, err);
    if (rc) return rc;
    char dir[4200];
    snprintf(dir, sizeof dir, "%s/checkpoints", scratch);
    if ((mkdir(scratch, 0777) && errno != EEXIST) || (mkdir(dir, 0777) && errno != EEXIST))
        return tb_fail(err, TB_EIO, "%s: cannot create: %s", scratch, strerror(errno));
    tb_sim s;
    rc = tb_fill(&s, sc, err);
    if (!rc) rc = tb_verlet_prepare(&s, err);
    if (!rc) tb_verlet_initial_forces(&s);
    int64_t end = tb_sim_rev_end_step(&s, 1);
    while (!rc && s.step < end) rc = tb_verlet_step(&s, err);
    if (!rc) rc = tb_checkpoint_write(&s, scratch, NULL, 0, err);
    fprintf(stderr, "drum: %lld particles settled for one revolution (%lld steps)\n",
            (long long)s.n, (long long)s.step);
    tb_sim_free(&s);
    return rc;
}

/* The settled state, restarted at time 0 with the method's dt. */
static int restart(tb_sim *s, const tb_scene *sc, const char *scratch, const study_method *m,
                   tb_arkode **ark, tb_error *err)
{
    int rc = tb_checkpoint_read_latest(s, scratch, sc, NULL, 0, err);
    if (rc) return rc;
    double tc = tb_scene_contact_time(sc);
    s->dt = s->scene.dt = tc / m->fraction;   /* ARKODE: the sampling interval */
    s->step = 0;
    s->grow_steps = 0;
    s->dissipated = s->work_wall = s->work_growth = 0.0;
    return study_start(s, m, 0, ark, err);
}

static double param_of(const study_method *m) { return m->kind == M_ARKODE ? m->rtol : m->fraction; }

/* The free surface of one frame: a straight line fitted to the highest
 * particle top in slices of the inner half of the drum (|x| < R/2), and the
 * mean downhill speed of the particles within 2.5 of it. */
typedef struct surface { double angle_deg, flow; int ok; } surface;

static surface surface_of(const tb_sim *s)
{
    enum { NB = 8 };
    double R = 0.5 * s->scene.diameter, top[NB];
    for (int b = 0; b < NB; b++) top[b] = -INFINITY;
    for (int64_t p = 0; p < s->n; p++) {
        double x = s->pos[p].x;
        if (fabs(x) >= 0.5 * R) continue;
        int b = (int)((x + 0.5 * R) / R * NB);
        double y = s->pos[p].y + 0.5 * s->diameter[p];
        if (b >= 0 && b < NB && y > top[b]) top[b] = y;
    }
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (int b = 0; b < NB; b++) {
        if (!isfinite(top[b])) continue;
        double x = -0.5 * R + (b + 0.5) * R / NB;
        sx += x; sy += top[b]; sxx += x * x; sxy += x * top[b];
        n++;
    }
    surface f = {0, 0, 0};
    if (n < 3) return f;
    double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), icpt = (sy - slope * sx) / n;
    f.angle_deg = atan(fabs(slope)) * 180.0 / M_PI;
    double tx = 1.0 / sqrt(1.0 + slope * slope), ty = slope * tx, sum = 0.0;
    int m = 0;
    for (int64_t p = 0; p < s->n; p++) {
        double x = s->pos[p].x;
        if (fabs(x) >= 0.5 * R || s->pos[p].y < icpt + slope * x - 2.5) continue;
        sum += s->vel[p].x * tx + s->vel[p].y * ty;
        m++;
    }
    f.flow = m ? fabs(sum / m) : 0.0;
    f.ok = 1;
    return f;
}

/* Mean and its standard error from BLOCKS block means. */
static void block_stats(const double *x, int n, double *mean, double *sem)
{
    double tot = 0, bm[BLOCKS];
    for (int k = 0; k < n; k++) tot += x[k];
    *mean = n ? tot / n : NAN;
    int per = n / BLOCKS;
    if (per < 1) { *sem = NAN; return; }
    double s2 = 0;
    for (int b = 0; b < BLOCKS; b++) {
        double acc = 0;
        for (int k = b * per; k < (b + 1) * per; k++) acc += x[k];
        bm[b] = acc / per;
    }
    double mb = 0;
    for (int b = 0; b < BLOCKS; b++) mb += bm[b] / BLOCKS;
    for (int b = 0; b < BLOCKS; b++) s2 += (bm[b] - mb) * (bm[b] - mb);
    *sem = sqrt(s2 / (BLOCKS - 1) / BLOCKS);
}

static double total_energy(const tb_sim *s)
{
    tb_energy e = tb_energy_compute(s);
    return e.kinetic + e.rotational + e.potential + e.elastic;
}

/* Positions after HORIZON_TC collision times against the reference: ARKODE at a tight tolerance
 * and the shortest sampling interval. The same at longer intervals measures
 * what applying resets and rebuilds only at interval ends costs. */
static int short_horizon(FILE *out, const tb_scene *sc, const char *scratch)
{
    tb_error err;
    study_method ms[160];
    int nm = 0;
    ms[nm++] = (study_method){M_ARKODE, 160, 1e-9, ARKODE_DORMAND_PRINCE_7_4_5, "reference"};
    for (double f = 10; f <= 80; f *= 2)
        ms[nm++] = (study_method){M_ARKODE, f, 1e-8, ARKODE_DORMAND_PRINCE_7_4_5, "arkode-interval"};
    study_method sweep[128];
    int ns = study_methods(sweep, 128, 2);
    for (int k = 0; k < ns; k++) {
        /* the tolerance sweep at the reference's interval, tighter than the reference excluded */
        if (sweep[k].kind == M_ARKODE && sweep[k].rtol < 1e-8) continue;
        if (sweep[k].kind == M_ARKODE) sweep[k].fraction = 160;
        ms[nm++] = sweep[k];
    }
    tb_vec3 *ref = NULL;
    int64_t n = 0;
    fprintf(out, "method,param,cpu_s,force_evals,rms_err_d,max_err_d\n");
    for (int k = 0; k < nm; k++) {
        const study_method *m = &ms[k];
        tb_sim s;
        tb_arkode *ark = NULL;
        if (restart(&s, sc, scratch, m, &ark, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
        /* the same end time 8 t_c for every method */
        int64_t steps = (int64_t)llround(HORIZON_TC * m->fraction);
        double cpu0 = study_cpu();
        int rc = 0;
        while (!rc && s.step < steps) rc = study_step(&s, ark, &err);
        double cpu = study_cpu() - cpu0;
        long work = steps;
        if (ark) { tb_arkode_stats st; tb_arkode_get_stats(ark, &st); work += st.rhs_evals; }
        /* an interval run is labelled by its interval, the rest by their own parameter */
        double param = m->kind == M_ARKODE && !strcmp(m->label, "arkode-interval") ? m->fraction
                                                                                  : param_of(m);
        if (rc) {
            fprintf(stderr, "%s %g: %s\n", m->label, param, err.msg);
            if (!ref) return 1;
            fprintf(out, "%s,%g,nan,nan,nan,nan\n", m->label, param);
        } else if (!ref) {
            n = s.n;
            ref = malloc((size_t)n * sizeof *ref);
            memcpy(ref, s.pos, (size_t)n * sizeof *ref);
            fprintf(stderr, "drum reference: %.3g CPU s\n", cpu);
        } else {
            double s2 = 0, mx = 0, ds = pow(2.0, 1.0 / 6.0);
            for (int64_t p = 0; p < n; p++) {
                tb_vec3 d = {s.pos[p].x - ref[p].x, s.pos[p].y - ref[p].y, s.pos[p].z - ref[p].z};
                double e2 = d.x * d.x + d.y * d.y + d.z * d.z;
                s2 += e2;
                if (e2 > mx) mx = e2;
            }
            fprintf(out, "%s,%g,%.4g,%ld,%.4e,%.4e\n", m->label, param, cpu, work,
                    sqrt(s2 / n) / ds, sqrt(mx) / ds);
        }
        fflush(out);
        tb_arkode_free(ark);
        tb_sim_free(&s);
    }
    free(ref);
    return 0;
}

static int long_window(FILE *out, const tb_scene *sc, const char *scratch, double revs)
{
    tb_error err;
    study_method ms[128];
    int nm = study_methods(ms, 128, 0);
    fprintf(out, "method,param,cpu_s,ke,ke_sem,angle_deg,angle_sem,flow,flow_sem,residual_per_rev\n");
    double window = revs * 2.0 * M_PI / sc->omega;
    for (int k = 0; k < nm; k++) {
        const study_method *m = &ms[k];
        tb_sim s;
        tb_arkode *ark = NULL;
        if (restart(&s, sc, scratch, m, &ark, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
        int64_t steps = (int64_t)llround(window / s.dt);
        int64_t every = (int64_t)llround(SAMPLE_EVERY / s.dt);
        if (every < 1) every = 1;
        int cap = (int)(steps / every) + 2, ns = 0;
        double *ke = malloc((size_t)cap * sizeof *ke), *ang = malloc((size_t)cap * sizeof *ang);
        double *flow = malloc((size_t)cap * sizeof *flow);
        double e0 = total_energy(&s), scale = tb_energy_scale(&s), mass = 0;
        for (int64_t p = 0; p < s.n; p++) mass += s.mass[p];
        double cpu = 0.0;
        int rc = 0;
        while (!rc && s.step < steps) {
            double c0 = study_cpu();
            rc = study_step(&s, ark, &err);
            cpu += study_cpu() - c0;
            if (!rc && s.step % every == 0 && ns < cap) {
                tb_energy e = tb_energy_compute(&s);
                surface f = surface_of(&s);
                ke[ns] = e.kinetic / (double)s.n;
                ang[ns] = f.ok ? f.angle_deg : NAN;
                flow[ns] = f.ok ? f.flow : NAN;
                ns++;
            }
        }
        if (rc) {
            fprintf(out, "%s,%g,nan,nan,nan,nan,nan,nan,nan,nan\n", m->label, param_of(m));
            fprintf(stderr, "%s t_c/%g: %s\n", m->label, m->fraction, err.msg);
        } else {
            double kem, kes, am, as, fm, fs;
            block_stats(ke, ns, &kem, &kes);
            block_stats(ang, ns, &am, &as);
            block_stats(flow, ns, &fm, &fs);
            double res = (total_energy(&s) - e0 - s.work_wall - s.work_growth + s.dissipated) / scale;
            fprintf(out, "%s,%g,%.4g,%.6g,%.3g,%.5g,%.3g,%.5g,%.3g,%.4e\n", m->label, param_of(m), cpu,
                    kem, kes, am, as, fm, fs, res / revs);
        }
        fflush(out);
        free(ke); free(ang); free(flow);
        tb_arkode_free(ark);
        tb_sim_free(&s);
    }
    return 0;
}

int study_drum(FILE *out_short, FILE *out_long, const char *scene_path, const char *scratch,
               double window_revs)
{
    tb_scene sc;
    tb_error err;
    if (settle(scene_path, scratch, &sc, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    if (out_short && short_horizon(out_short, &sc, scratch)) return 1;
    if (out_long && long_window(out_long, &sc, scratch, window_revs)) return 1;
    return 0;
}
