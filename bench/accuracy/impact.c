/* Problems 1 and 2 of the study, and the stiff measurement: single impacts,
 * each timed over many repetitions of its stepping loop alone. */
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "pairlist.h"
#include "study.h"
#include "verlet.h"

#define MIN_CPU 0.05   /* seconds of stepping per measurement, for a stable figure */

/* The lightest pair of the paper's scenes: two small spheres of d_s - 0.2. */
static double lightest_d(void) { return pow(2.0, 1.0 / 6.0) - 0.2; }

typedef struct impact {
    double e, tcont;          /* head-on: restitution, contact time */
    double vx, vy, spin;      /* oblique: rebound velocity and spin (lab frame) */
    double cpu, work;         /* stepping CPU seconds and force evaluations */
    int failed;
} impact;

/* The root of the cubic Hermite interpolant of g between two samples. */
static double hermite_root(double t0, double g0, double d0, double t1, double g1, double d1)
{
    double h = t1 - t0, lo = 0.0, hi = 1.0;
    for (int it = 0; it < 60; it++) {
        double s = 0.5 * (lo + hi), s2 = s * s, s3 = s2 * s;
        double g = (2 * s3 - 3 * s2 + 1) * g0 + (s3 - 2 * s2 + s) * h * d0 + (-2 * s3 + 3 * s2) * g1 +
                   (s3 - s2) * h * d1;
        if ((g > 0) == (g0 > 0)) lo = s;
        else hi = s;
    }
    return t0 + 0.5 * (lo + hi) * h;
}

static long work_of(const tb_sim *s, tb_arkode *ark, int64_t steps)
{
    (void)s;
    if (!ark) return (long)steps;
    tb_arkode_stats st;
    tb_arkode_get_stats(ark, &st);
    return st.rhs_evals + (long)steps;   /* + the force evaluation at each interval's end */
}

/* One head-on collision of the lightest pair at closing speed 1. */
static impact headon_once(const study_method *m, double kn, double tc)
{
    impact r;
    memset(&r, 0, sizeof r);
    double d = lightest_d();
    double dt = m->kind == M_ARKODE ? tc / 20.0 : tc / m->fraction;
    tb_scene sc = study_scene(6.0, 6.0, 0.0, 0.0, dt);
    sc.kn = kn;
    tb_sim s;
    tb_error err;
    if (tb_sim_create(&s, &sc, 2, &err)) { r.failed = 1; return r; }
    for (int p = 0; p < 2; p++) {
        s.id[p] = p;
        s.diameter[p] = s.dcontact[p] = d;
    }
    tb_sim_set_masses(&s);
    s.pos[0] = (tb_vec3){0, 0, 3.0 - 0.5 * d - 0.01};
    s.pos[1] = (tb_vec3){0, 0, 3.0 + 0.5 * d + 0.01};
    s.vel[0].z = 0.5;
    s.vel[1].z = -0.5;
    tb_arkode *ark = NULL;
    if (study_start(&s, m, 1, &ark, &err)) { r.failed = 1; tb_sim_free(&s); return r; }
    double cpu0 = study_cpu();
    double g_prev = s.pos[1].z - s.pos[0].z - d, gd_prev = s.vel[1].z - s.vel[0].z;
    double t_in = -1.0, t_out = -1.0;
    int64_t steps = 0;
    while (steps < 100000) {
        if (study_step(&s, ark, &err)) { r.failed = 1; break; }
        steps++;
        double g = s.pos[1].z - s.pos[0].z - d, gd = s.vel[1].z - s.vel[0].z;
        double t = tb_sim_time(&s);
        if (t_in < 0 && g < 0 && g_prev >= 0) t_in = hermite_root(t - dt, g_prev, gd_prev, t, g, gd);
        if (t_in >= 0 && g >= 0 && g_prev < 0) {
            t_out = hermite_root(t - dt, g_prev, gd_prev, t, g, gd);
            break;
        }
        g_prev = g;
        gd_prev = gd;
    }
    r.cpu = study_cpu() - cpu0;
    r.work = (double)work_of(&s, ark, steps);
    r.e = s.vel[1].z - s.vel[0].z;
    r.tcont = t_out - t_in;
    if (t_out < 0) r.failed = 1;
    tb_arkode_free(ark);
    tb_sim_free(&s);
    return r;
}

typedef impact (*impact_fn)(const study_method *m, double param, double tc);

/* Repeats a measurement until MIN_CPU seconds of stepping; the per-run cost. */
static impact repeat(impact_fn fn, const study_method *m, double param, double tc)
{
    impact first = fn(m, param, tc), r;
    double cpu = first.cpu;
    int reps = 1;
    while (!first.failed && cpu < MIN_CPU && reps < 100000) {
        r = fn(m, param, tc);
        cpu += r.cpu;
        reps++;
    }
    first.cpu = cpu / reps;
    return first;
}

static double param_of(const study_method *m) { return m->kind == M_ARKODE ? m->rtol : m->fraction; }

int study_headon(FILE *out, double kn)
{
    double d = lightest_d(), meff = 0.5 * d * d * d, gn = 5.0;
    double beta = gn / (2.0 * meff), wd = sqrt(kn / meff - beta * beta);
    double tc = M_PI / wd, e_exact = exp(-beta * tc);
    study_method ms[128];
    int n = study_methods(ms, 128, 1);
    fprintf(out, "method,param,cpu_s,force_evals,e,e_err,tc_err\n");
    for (int k = 0; k < n; k++) {
        impact r = repeat(headon_once, &ms[k], kn, tc);
        if (r.failed) { fprintf(out, "%s,%g,nan,nan,nan,nan,nan\n", ms[k].label, param_of(&ms[k])); continue; }
        fprintf(out, "%s,%g,%.4g,%.0f,%.9f,%.4e,%.4e\n", ms[k].label, param_of(&ms[k]), r.cpu, r.work,
                r.e, (r.e - e_exact) / e_exact, (r.tcont - tc) / tc);
        fflush(out);
    }
    fprintf(stderr, "headon kn %g: t_c %.6g, e %.9f (analytic)\n", kn, tc, e_exact);
    return 0;
}

/* The lightest sphere (the paper's small species: gamma_s 2, mu 0.1) hits the
 * rough curved wall, turning at omega = 0.2, at 45 degrees with speed 1, no
 * gravity; the rebound velocity and spin once it has left the wall. dt is a
 * fraction of the scene's t_c, the lightest pair's (this wall contact lasts
 * sqrt(2) times longer: m_eff = m). */
static impact oblique_once(const study_method *m, double unused, double tc)
{
    (void)unused;
    impact r;
    memset(&r, 0, sizeof r);
    double dt = m->kind == M_ARKODE ? tc / 20.0 : tc / m->fraction;
    tb_scene sc = study_scene(10.0, 10.0, 0.2, 0.0, dt);
    sc.species[0].gamma_s = sc.gamma_s_pair[0][0] = 2.0;
    sc.species[0].mu = sc.mu_pair[0][0] = 0.1;
    tb_sim s;
    tb_error err;
    if (tb_sim_create(&s, &sc, 1, &err)) { r.failed = 1; return r; }
    double d = lightest_d(), R = 5.0;
    s.id[0] = 0;
    s.diameter[0] = s.dcontact[0] = d;
    tb_sim_set_masses(&s);
    s.pos[0] = (tb_vec3){-0.2, -(R - 0.5 * d - 0.02), 5.0};
    s.vel[0] = (tb_vec3){sqrt(0.5), -sqrt(0.5), 0.0};
    tb_arkode *ark = NULL;
    if (study_start(&s, m, 1, &ark, &err)) {
        fprintf(stderr, "oblique %s: %s\n", m->label, err.msg);
        r.failed = 1;
        tb_sim_free(&s);
        return r;
    }
    double cpu0 = study_cpu();
    int64_t steps = 0;
    int touched = 0;
    while (steps < 100000) {
        if (study_step(&s, ark, &err)) { r.failed = 1; fprintf(stderr, "oblique %s: %s\n", m->label, err.msg); break; }
        steps++;
        double gap = R - hypot(s.pos[0].x, s.pos[0].y) - 0.5 * d;
        if (gap < 0) touched = 1;
        else if (touched) break;
    }
    r.cpu = study_cpu() - cpu0;
    r.work = (double)work_of(&s, ark, steps);
    r.vx = s.vel[0].x;
    r.vy = s.vel[0].y;
    r.spin = s.omega[0].z;
    if (!touched) r.failed = 1;
    tb_arkode_free(ark);
    tb_sim_free(&s);
    return r;
}

int study_oblique(FILE *out)
{
    double d = lightest_d(), meff = 0.5 * d * d * d, kn = 1000.0, gn = 5.0;
    double beta = gn / (2.0 * meff), tc = M_PI / sqrt(kn / meff - beta * beta);
    /* the reference: the chosen pair at a tolerance below every measured one */
    study_method ref = {M_ARKODE, 0, 1e-11, ARKODE_DORMAND_PRINCE_7_4_5, "reference"};
    impact R = oblique_once(&ref, 0, tc);
    if (R.failed) { fprintf(stderr, "oblique: the reference failed\n"); return 1; }
    double speed0 = hypot(R.vx, R.vy), angle0 = atan2(R.vx, R.vy) * 180.0 / M_PI;
    fprintf(stderr, "oblique: t_c %.6g; reference rebound speed %.9f, angle %.6f deg, spin %.9f\n",
            tc, speed0, angle0, R.spin);
    study_method ms[128];
    int n = study_methods(ms, 128, 1);
    fprintf(out, "method,param,cpu_s,force_evals,speed_err,angle_err_deg,spin_err,max_err\n");
    for (int k = 0; k < n; k++) {
        impact r = repeat(oblique_once, &ms[k], 0, tc);
        if (r.failed) { fprintf(out, "%s,%g,nan,nan,nan,nan,nan,nan\n", ms[k].label, param_of(&ms[k])); continue; }
        double se = (hypot(r.vx, r.vy) - speed0) / speed0;
        double ae = atan2(r.vx, r.vy) * 180.0 / M_PI - angle0;
        double we = (r.spin - R.spin) / fabs(R.spin);
        double mx = fmax(fabs(se), fabs(we));
        fprintf(out, "%s,%g,%.4g,%.0f,%.4e,%.4e,%.4e,%.4e\n", ms[k].label, param_of(&ms[k]), r.cpu,
                r.work, se, ae, we, mx);
        fflush(out);
    }
    return 0;
}

/* ---- the stiffest scene: explicit ERKStep against implicit ARKStep ------ */

typedef struct stiff_case {
    const char *name;
    double kn;
    int resting;     /* 0: head-on impact; 1: a sphere resting on the wall */
} stiff_case;

/* Builds the problem's sim and the ODE behind tb_arkode (not stepped by it). */
static int stiff_sim(tb_sim *s, const stiff_case *c, tb_arkode **ark, double *t_end,
                     double *exact)
{
    double d = lightest_d(), m = d * d * d;
    tb_scene sc = study_scene(6.0, 6.0, 0.0, c->resting ? 5.0 : 0.0, 1.0);
    sc.kn = c->kn;
    tb_error err;
    int n = c->resting ? 1 : 2;
    if (tb_sim_create(s, &sc, n, &err)) return -1;
    for (int p = 0; p < n; p++) {
        s->id[p] = p;
        s->diameter[p] = s->dcontact[p] = d;
    }
    tb_sim_set_masses(s);
    if (c->resting) {
        /* from 1% of the static overlap m g / k_n off, for 10 time units */
        double delta = m * 5.0 / c->kn;
        s->pos[0] = (tb_vec3){0, -(3.0 - 0.5 * d + 1.01 * delta), 3.0};
        *t_end = 10.0;
        *exact = delta;
    } else {
        double meff = 0.5 * m, beta = 5.0 / (2.0 * meff), wd = sqrt(c->kn / meff - beta * beta);
        s->pos[0] = (tb_vec3){0, 0, 3.0 - 0.5 * d - 1e-4};
        s->pos[1] = (tb_vec3){0, 0, 3.0 + 0.5 * d + 1e-4};
        s->vel[0].z = 0.5;
        s->vel[1].z = -0.5;
        *t_end = 2.0 * M_PI / wd;
        *exact = exp(-beta * M_PI / wd);
    }
    study_method m0 = {M_ARKODE, 0, 1e-6, ARKODE_DORMAND_PRINCE_7_4_5, ""};
    return study_start(s, &m0, 1, ark, &err);
}

static double stiff_measure(const stiff_case *c, N_Vector y, int n)
{
    double *yy = N_VGetArrayPointer(y);
    if (c->resting) {
        double d = lightest_d();
        return -yy[1] - (3.0 - 0.5 * d);   /* overlap with the wall below */
    }
    (void)n;
    return yy[6 + 5] - yy[6 + 2];          /* vz1 - vz0 after the impact: e */
}

int study_stiff(FILE *out)
{
    const stiff_case cases[] = {{"headon-kn1e7", 1e7, 0}, {"resting-kn1e7", 1e7, 1}};
    fprintf(out, "case,method,rtol,cpu_s,rhs_evals,steps,rel_err\n");
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        for (int implicit = 0; implicit < 2; implicit++) {
            for (int e = 3; e <= 9; e++) {
                double rtol = pow(10.0, -e);
                tb_sim s;
                tb_arkode *ark;
                double t_end, exact;
                if (stiff_sim(&s, &cases[c], &ark, &t_end, &exact)) return 1;
                N_Vector y = N_VClone(tb_arkode_state(ark));
                N_VScale(1.0, tb_arkode_state(ark), y);
                SUNContext ctx = tb_arkode_context(ark);
                void *user = NULL;
                /* the user data of the RHS is the tb_arkode itself */
                user = ark;
                void *mem;
                SUNMatrix A = NULL;
                SUNLinearSolver LS = NULL;
                if (implicit) {
                    mem = ARKStepCreate(NULL, tb_arkode_rhs, 0.0, y, ctx);
                    A = SUNDenseMatrix(N_VGetLength(y), N_VGetLength(y), ctx);
                    LS = SUNLinSol_Dense(y, A, ctx);
                    ARKStepSetLinearSolver(mem, LS, A);
                    ARKStepSetUserData(mem, user);
                    ARKStepSStolerances(mem, rtol, 1e-3 * rtol);
                    ARKStepSetMaxNumSteps(mem, 1000000);
                } else {
                    mem = ERKStepCreate(tb_arkode_rhs, 0.0, y, ctx);
                    ERKStepSetUserData(mem, user);
                    ERKStepSStolerances(mem, rtol, 1e-3 * rtol);
                    ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5);
                    ERKStepSetMaxNumSteps(mem, 10000000);
                }
                double t = 0.0, cpu0 = study_cpu();
                int flag = implicit ? ARKStepEvolve(mem, t_end, y, &t, ARK_NORMAL)
                                    : ERKStepEvolve(mem, t_end, y, &t, ARK_NORMAL);
                double cpu = study_cpu() - cpu0;
                long nfe = 0, nfi = 0, nst = 0;
                if (implicit) {
                    ARKStepGetNumRhsEvals(mem, &nfe, &nfi);
                    long nje = 0;
                    ARKStepGetNumLinRhsEvals(mem, &nje);   /* finite-difference Jacobian columns */
                    nfi += nje;
                    ARKStepGetNumSteps(mem, &nst);
                } else {
                    ERKStepGetNumRhsEvals(mem, &nfe);
                    ERKStepGetNumSteps(mem, &nst);
                }
                double got = stiff_measure(&cases[c], y, (int)s.n);
                fprintf(out, "%s,%s,%g,%.4g,%ld,%ld,%.4e\n", cases[c].name,
                        implicit ? "ARKStep-SDIRK" : "ERKStep-DP5(4)", rtol, cpu, nfe + nfi, nst,
                        flag < 0 ? NAN : (got - exact) / exact);
                fflush(out);
                if (implicit) { ARKStepFree(&mem); SUNLinSolFree(LS); SUNMatDestroy(A); }
                else ERKStepFree(&mem);
                N_VDestroy(y);
                tb_arkode_free(ark);
                tb_sim_free(&s);
            }
        }
    }
    return 0;
}
