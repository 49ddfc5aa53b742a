#include "arkode.h"

#include <arkode/arkode_erkstep.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>

#include "pair_contact.h"
#include "energy.h"
#include "guard.h"
#include "neighbor.h"
#include "verlet.h"
#include "wall.h"

/* [choice] Dormand-Prince 5(4): the cheapest pair per digit in the measured
 * work-precision of docs/accuracy.md at the tolerances a reference needs. */
#define TB_ARKODE_DEFAULT_TABLE ARKODE_DORMAND_PRINCE_7_4_5

/* The list is rebuilt once some particle has moved skin/4 since the last
 * build, so that within the next interval it may move another skin/4 before
 * a pair could be missed; a move past skin/2 means the interval is too long. */
#define TB_ARKODE_REBUILD_FRACTION 0.25

struct tb_arkode {
    tb_sim *s;
    SUNContext ctx;
    void *mem;
    N_Vector y;
    /* the layout of y: offsets in doubles */
    int64_t n, npairs;
    int64_t off_pos, off_vel, off_omega, off_u, off_wall, off_plate[2], off_acc, len;
    /* scratch of the right-hand side */
    tb_vec3 *f, *tq;
    double *overlap;   /* per particle: largest overlap / d_ij in the last evaluation */
    /* dissipated energy and wall work before y's accumulators, which count
     * from the last pack (a start, reset or resize) */
    double d_base, w_base;
    long resizes, resets, root_resets;
    int *rootdir, *rootsfound;   /* per history slot, for ERKStep's root finding */
    int nroots;
    char msg[512];     /* ERKStep's last error message */
};

tb_arkode_opts tb_arkode_scene_opts(const tb_scene *sc)
{
    tb_arkode_opts o;
    o.rtol = sc->rtol;
    o.atol = sc->atol;
    o.table = -1;
    return o;
}

static void layout(tb_arkode *a)
{
    const tb_sim *s = a->s;
    a->n = s->n;
    a->npairs = s->has_history ? s->pairs.n : 0;
    int64_t o = 0;
    a->off_pos = o; o += 3 * a->n;
    a->off_vel = o; o += 3 * a->n;
    a->off_omega = o; o += 3 * a->n;
    a->off_u = o; o += 3 * a->npairs;
    a->off_wall = o; if (s->wall_u) o += 3 * a->n;
    for (int k = 0; k < 2; k++) { a->off_plate[k] = o; if (s->plate_u[k]) o += 3 * a->n; }
    a->off_acc = o; o += 2;
    a->len = o;
}

static tb_vec3 *vecs(N_Vector y, int64_t off) { return (tb_vec3 *)(N_VGetArrayPointer(y) + off); }

static void copy3(tb_vec3 *dst, const tb_vec3 *src, int64_t n)
{
    if (n > 0) memcpy(dst, src, (size_t)n * sizeof *dst);
}

/* sim -> y (the accumulators restart at zero) */
static void pack(tb_arkode *a, N_Vector y)
{
    tb_sim *s = a->s;
    copy3(vecs(y, a->off_pos), s->pos, a->n);
    copy3(vecs(y, a->off_vel), s->vel, a->n);
    copy3(vecs(y, a->off_omega), s->omega, a->n);
    if (a->npairs) copy3(vecs(y, a->off_u), s->pairs.u, a->npairs);
    if (s->wall_u) copy3(vecs(y, a->off_wall), s->wall_u, a->n);
    for (int k = 0; k < 2; k++)
        if (s->plate_u[k]) copy3(vecs(y, a->off_plate[k]), s->plate_u[k], a->n);
    double *acc = N_VGetArrayPointer(y) + a->off_acc;
    a->d_base = s->dissipated;
    a->w_base = s->work_wall;
    acc[0] = acc[1] = 0.0;
}

/* y -> sim */
static void unpack(tb_arkode *a, N_Vector y)
{
    tb_sim *s = a->s;
    copy3(s->pos, vecs(y, a->off_pos), a->n);
    copy3(s->vel, vecs(y, a->off_vel), a->n);
    copy3(s->omega, vecs(y, a->off_omega), a->n);
    if (a->npairs) copy3(s->pairs.u, vecs(y, a->off_u), a->npairs);
    if (s->wall_u) copy3(s->wall_u, vecs(y, a->off_wall), a->n);
    for (int k = 0; k < 2; k++)
        if (s->plate_u[k]) copy3(s->plate_u[k], vecs(y, a->off_plate[k]), a->n);
    const double *acc = N_VGetArrayPointer(y) + a->off_acc;
    s->dissipated = a->d_base + acc[0];
    s->work_wall = a->w_base + acc[1];
}

/* The rates of the whole state, with the geometry of contact_geometry.h
 * (the force pass's: tests/test_arkode_forces.c holds them equal). */
static void rates(tb_arkode *a, N_Vector y, N_Vector ydot)
{
    tb_sim *s = a->s;
    const tb_scene *sc = &s->scene;
    const tb_vec3 *pos = vecs(y, a->off_pos), *vel = vecs(y, a->off_vel);
    const tb_vec3 *om = vecs(y, a->off_omega);
    const tb_vec3 *u = a->npairs ? vecs(y, a->off_u) : NULL;
    tb_vec3 *du = a->npairs ? vecs(ydot, a->off_u) : NULL;
    /* no step: the resets are root-found (reset_roots) */
    tb_contact_params cp = tb_contact_params_of(sc, 0.0);
    double power = 0.0, work = 0.0;
    for (int64_t p = 0; p < a->n; p++) {
        a->f[p] = v3(0.0, 0.0, 0.0);
        a->tq[p] = v3(0.0, 0.0, 0.0);
        a->overlap[p] = 0.0;
    }

    /* the pairs: pair_contact.h's contact, the force pass's, at this state */
    tb_pair_view pv = {pos, vel, om, NULL, NULL, s->dcontact, s->species, sc};
    const tb_pairlist *pl = &s->pairs;
    for (int64_t k = 0; k < pl->n; k++) {
        int32_t i = pl->i[k], j = pl->j[k];
        if (du) du[k] = v3(0.0, 0.0, 0.0);
        tb_vec3 r = v3_sub(pos[i], pos[j]);
        double dij = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
        if (!tb_pair_touching(r, dij)) continue;
        tb_pair_in in = tb_pair_inputs(&pv, i, j, r, dij, s->has_transverse, 0);
        tb_vec3 uc = u ? u[k] : v3(0.0, 0.0, 0.0);
        tb_pair_out c;
        tb_vec3 vs = tb_pair_eval(&cp, &in, u ? &uc : NULL, s->has_transverse, u != NULL, 0, &c);
        power += c.diss;
        a->f[i] = v3_add(a->f[i], c.f);
        a->f[j] = v3_sub(a->f[j], c.f);
        a->tq[i] = v3_add(a->tq[i], tb_pair_torque(0.5 * s->dcontact[i], &c, 1));
        a->tq[j] = v3_add(a->tq[j], tb_pair_torque(0.5 * s->dcontact[j], &c, 0));
        if (du) du[k] = vs;
        if (c.overlap > a->overlap[i]) a->overlap[i] = c.overlap;
        if (c.overlap > a->overlap[j]) a->overlap[j] = c.overlap;
    }

    /* the boundaries (wall.h's tb_boundary_contact, Verlet's own), each
     * with, when rough, a history of its own */
    const tb_vec3 *uw[TB_NWALLS] = {NULL, NULL, NULL};
    tb_vec3 *duw[TB_NWALLS] = {NULL, NULL, NULL};
    const tb_vec3 *hist[TB_NWALLS] = {s->wall_u, s->plate_u[0], s->plate_u[1]};
    int64_t off[TB_NWALLS] = {a->off_wall, a->off_plate[0], a->off_plate[1]};
    for (int b = 0; b < TB_NWALLS; b++)
        if (hist[b]) { uw[b] = vecs(y, off[b]); duw[b] = vecs(ydot, off[b]); }
    for (int64_t p = 0; p < a->n; p++) {
        double ap = 0.5 * s->dcontact[p];
        /* wall.h's boundary contact, in rate form, adding to p's sums */
        tb_wall_result acc = {a->f[p], a->tq[p], power, work, a->overlap[p]};
        for (int b = 0; b < TB_NWALLS; b++) {
            if (duw[b]) duw[b][p] = v3(0.0, 0.0, 0.0);
            tb_wall_geom wg = tb_wall_geometry(sc, b, pos[p], ap);
            if (!wg.touching) continue;
            tb_vec3 uc = uw[b] ? uw[b][p] : v3(0.0, 0.0, 0.0);
            tb_contact_result cr = tb_boundary_contact(s, &cp, 0, p, &wg, vel[p], om[p], NULL, NULL,
                                                       uw[b] ? &uc : NULL, &acc);
            if (duw[b] && wg.rough && s->has_transverse) duw[b][p] = cr.vs;
        }
        a->f[p] = acc.f;
        a->tq[p] = acc.torque;
        power = acc.diss;
        work = acc.work;
        a->overlap[p] = acc.overlap;
        a->f[p].y -= s->mass[p] * sc->gravity;
    }

    tb_vec3 *dpos = vecs(ydot, a->off_pos), *dvel = vecs(ydot, a->off_vel);
    tb_vec3 *dom = vecs(ydot, a->off_omega);
    for (int64_t p = 0; p < a->n; p++) {
        dpos[p] = vel[p];
        dvel[p] = v3_scale(a->f[p], s->inv_mass[p]);
        dom[p] = v3_scale(a->tq[p], s->inv_inertia[p]);
    }
    double *dacc = N_VGetArrayPointer(ydot) + a->off_acc;
    dacc[0] = power;
    dacc[1] = work;
}

int tb_arkode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user_data)
{
    (void)t;   /* autonomous within an interval: the diameters change only between */
    rates(user_data, y, ydot);
    return 0;
}

/* Every history slot (pairs, wall, plates: contiguous in y from off_u) in
 * the order of y. */
static int64_t history_slots(const tb_arkode *a) { return (a->off_acc - a->off_u) / 3; }

static tb_vec3 *history_slot(tb_arkode *a, int64_t k)
{
    tb_sim *s = a->s;
    if (k < a->npairs) return &s->pairs.u[k];
    k -= a->npairs;
    tb_vec3 *u[3] = {s->wall_u, s->plate_u[0], s->plate_u[1]};
    for (int q = 0; q < 3; q++) {
        if (!u[q]) continue;
        if (k < s->n) return &u[q][k];
        k -= s->n;
    }
    return NULL;
}

/* Two root functions per history slot k (nh slots): g_k = history_reset^2 -
 * |u_k|^2, falling through zero where |u| reaches the reset; and g_{nh+k},
 * the slot's gap (distance minus contact distance), rising through zero
 * where its contact ends. ERKStep stops at either, so that the history is
 * reset where it happens rather than at the interval's end. */
static int reset_roots(sunrealtype t, N_Vector y, sunrealtype *g, void *user_data)
{
    (void)t;
    tb_arkode *a = user_data;
    const tb_sim *s = a->s;
    const tb_scene *sc = &s->scene;
    double reset2 = tb_contact_params_of(sc, 0.0).reset2;
    int64_t nh = a->nroots / 2;
    const tb_vec3 *u = vecs(y, a->off_u), *pos = vecs(y, a->off_pos);
    for (int64_t k = 0; k < nh; k++) g[k] = tb_history_margin(u[k], reset2);
    /* the gaps of contact_geometry.h, in the order of the history slots */
    double *gap = g + nh;
    for (int64_t k = 0; k < a->npairs; k++) {
        int32_t i = s->pairs.i[k], j = s->pairs.j[k];
        gap[k] = tb_pair_gap(v3_sub(pos[i], pos[j]), tb_pair_dij(s->dcontact[i], s->dcontact[j]));
    }
    int64_t k = a->npairs;
    const tb_vec3 *hist[TB_NWALLS] = {s->wall_u, s->plate_u[0], s->plate_u[1]};
    for (int b = 0; b < TB_NWALLS; b++)
        if (hist[b])
            for (int64_t p = 0; p < s->n; p++, k++)
                gap[k] = tb_wall_gap(sc, b, pos[p], 0.5 * s->dcontact[p]);
    return 0;
}

/* (Re)arms the root finding for the current layout (after a start or resize). */
static int arm_roots(tb_arkode *a)
{
    int64_t nh = history_slots(a);
    if (2 * nh > INT32_MAX) return -1;
    free(a->rootdir);
    free(a->rootsfound);
    a->nroots = (int)(2 * nh);
    a->rootdir = malloc(((size_t)a->nroots + 1) * sizeof *a->rootdir);
    a->rootsfound = malloc(((size_t)a->nroots + 1) * sizeof *a->rootsfound);
    if (!a->rootdir || !a->rootsfound) return -1;
    /* |u| growing through the reset; a gap opening */
    for (int64_t k = 0; k < nh; k++) { a->rootdir[k] = -1; a->rootdir[nh + k] = 1; }
    int flag = ERKStepRootInit(a->mem, a->nroots, nh ? reset_roots : NULL);
    if (!flag && nh) flag = ERKStepSetRootDirection(a->mem, a->rootdir);
    if (!flag && nh) flag = ERKStepSetNoInactiveRootWarn(a->mem);
    return flag;
}

static void error_handler(int code, const char *module, const char *function, char *msg,
                          void *data)
{
    tb_arkode *a = data;
    snprintf(a->msg, sizeof a->msg, "%s %s (%d): %s", module, function, code, msg);
}

static int alloc_scratch(tb_arkode *a)
{
    size_t n = (size_t)a->s->n + 1;
    a->f = calloc(n, sizeof *a->f);
    a->tq = calloc(n, sizeof *a->tq);
    a->overlap = calloc(n, sizeof *a->overlap);
    return a->f && a->tq && a->overlap;
}

static int fail_sundials(tb_arkode *a, tb_error *err, const char *what, int flag)
{
    return tb_fail(err, TB_EBLOWUP, "numerical blow-up at step %lld: ARKODE %s failed: %s%s%s",
                   (long long)a->s->step, what, ERKStepGetReturnFlagName(flag),
                   a->msg[0] ? ": " : "", a->msg);
}

int tb_arkode_create(tb_arkode **out, tb_sim *s, const tb_arkode_opts *opts, tb_error *err)
{
    *out = NULL;
    if (!(opts->rtol > 0.0) || !(opts->atol > 0.0))
        return tb_fail(err, TB_EINVAL, "%s: [run] rtol and atol must be > 0 for arkode (got %g, %g)",
                       s->scene.path, opts->rtol, opts->atol);
    tb_arkode *a = calloc(1, sizeof *a);
    if (!a) return tb_fail(err, TB_ENOMEM, "out of memory for the ARKODE integrator");
    a->s = s;
    layout(a);
    if (!alloc_scratch(a) || SUNContext_Create(NULL, &a->ctx) ||
        !(a->y = N_VNew_Serial((sunindextype)a->len, a->ctx))) {
        long long len = (long long)a->len;
        tb_arkode_free(a);
        return tb_fail(err, TB_ENOMEM, "out of memory for the ARKODE state (%lld values)", len);
    }
    pack(a, a->y);
    double t0 = tb_sim_time(s);
    a->mem = ERKStepCreate(tb_arkode_rhs, t0, a->y, a->ctx);
    int flag = a->mem ? 0 : -1;
    if (!flag) flag = ERKStepSetUserData(a->mem, a);
    if (!flag) flag = ERKStepSetErrHandlerFn(a->mem, error_handler, a);
    if (!flag) flag = ERKStepSStolerances(a->mem, opts->rtol, opts->atol);
    if (!flag) flag = ERKStepSetTableNum(a->mem, opts->table >= 0 ? (ARKODE_ERKTableID)opts->table
                                                                  : TB_ARKODE_DEFAULT_TABLE);
    /* an interval is short; the count only guards against a stalled step */
    if (!flag) flag = ERKStepSetMaxNumSteps(a->mem, 100000);
    /* a contact onset is a jump in the force (Eq. 1's damping starts at
     * -gamma_n vn): at tight tolerances the step must shrink by many decades
     * to pass it, more than ERKStep's default 7 failed attempts allow */
    if (!flag) flag = ERKStepSetMaxErrTestFails(a->mem, 40);
    if (!flag) flag = arm_roots(a);
    if (flag) {
        tb_arkode_free(a);
        return tb_fail(err, TB_EINVAL, "ARKODE setup failed (flag %d)", flag);
    }
    *out = a;
    return TB_OK;
}

void tb_arkode_free(tb_arkode *a)
{
    if (!a) return;
    if (a->mem) ERKStepFree(&a->mem);
    if (a->y) N_VDestroy(a->y);
    if (a->ctx) SUNContext_Free(&a->ctx);
    free(a->f); free(a->tq); free(a->overlap);
    free(a->rootdir); free(a->rootsfound);
    free(a);
}

/* The history resets of MODEL.md at the interval's end, on the state in s:
 * the contact gone, or |u| > history_reset (both found inside the interval
 * by the root finding already; this catches what it could not, such as a
 * contact that ended and began again between two of ERKStep's steps). */
static int apply_resets(tb_arkode *a)
{
    tb_sim *s = a->s;
    const tb_scene *sc = &s->scene;
    double reset2 = tb_contact_params_of(sc, 0.0).reset2, kg = sc->kg;
    int changed = 0;
    if (a->npairs) {
        const tb_pairlist *pl = &s->pairs;
        for (int64_t k = 0; k < pl->n; k++) {
            int32_t i = pl->i[k], j = pl->j[k];
            tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
            if (!tb_pair_touching(r, tb_pair_dij(s->dcontact[i], s->dcontact[j])) ||
                tb_history_over(pl->u[k], reset2))
                changed |= tb_history_separate(&pl->u[k], kg, &s->dissipated);
        }
    }
    tb_vec3 *hist[TB_NWALLS] = {s->wall_u, s->plate_u[0], s->plate_u[1]};
    for (int64_t p = 0; p < s->n; p++) {
        double ap = 0.5 * s->dcontact[p];
        for (int b = 0; b < TB_NWALLS; b++) {
            if (!hist[b]) continue;
            tb_vec3 *ub = &hist[b][p];
            tb_wall_geom wg = tb_wall_geometry(sc, b, s->pos[p], ap);
            int reset = tb_wall_separate(&wg, ub, kg, &s->dissipated);
            if (!reset && tb_history_over(*ub, reset2))
                reset = tb_history_separate(ub, kg, &s->dissipated);
            changed |= reset;
        }
    }
    return changed;
}

static void set_contact_diameters(tb_sim *s)
{
    double g = tb_growth_scale(s, s->step);
    for (int64_t p = 0; p < s->n; p++) s->dcontact[p] = g == 1.0 ? s->diameter[p] : s->diameter[p] * g;
}

/* Force, torque and overlaps at the state in a->y (which is s's state). */
static void end_forces(tb_arkode *a)
{
    tb_sim *s = a->s;
    N_Vector ydot = N_VClone(a->y);
    if (!ydot) return;
    rates(a, a->y, ydot);
    N_VDestroy(ydot);
    copy3(s->force, a->f, s->n);
    copy3(s->torque, a->tq, s->n);
    double over = 0.0;
    int64_t over_at = 0;
    for (int64_t p = 0; p < s->n; p++)
        if (a->overlap[p] > over) {
            over = a->overlap[p];
            over_at = p;
        }
    s->step_overlap = over;
    s->step_overlap_at = over_at;
    if (over > s->max_overlap) s->max_overlap = over;
}

int tb_arkode_step(tb_arkode *a, tb_sim *s, tb_error *err)
{
    a->msg[0] = 0;
    double t1 = (double)(s->step + 1) * s->dt, tret = 0.0;
    for (;;) {
        int flag = ERKStepSetStopTime(a->mem, t1);
        if (flag >= 0) flag = ERKStepEvolve(a->mem, t1, a->y, &tret, ARK_NORMAL);
        if (flag < 0) return fail_sundials(a, err, "ERKStepEvolve", flag);
        if (flag != ARK_ROOT_RETURN) break;
        /* a history reached history_reset, or a contact ended, inside the
         * interval: reset it there (a contact that ends with u = 0 changes nothing) */
        unpack(a, a->y);
        if (ERKStepGetRootInfo(a->mem, a->rootsfound) < 0)
            return fail_sundials(a, err, "ERKStepGetRootInfo", -1);
        int changed = 0, nh = a->nroots / 2;
        for (int k = 0; k < a->nroots; k++)
            if (a->rootsfound[k])
                changed |= tb_history_separate(history_slot(a, k % nh), s->scene.kg, &s->dissipated);
        if (changed) {
            pack(a, a->y);
            flag = ERKStepReset(a->mem, tret, a->y);
            if (flag < 0) return fail_sundials(a, err, "ERKStepReset", flag);
            a->root_resets++;
        }
        if (tret >= t1) break;
    }
    unpack(a, a->y);
    s->step++;

    int changed = apply_resets(a);
    if (s->step <= s->grow_steps) {
        /* the settling growth, as Verlet does it: its elastic work is exact */
        double before = tb_energy_compute(s).elastic;
        set_contact_diameters(s);
        s->work_growth += tb_energy_compute(s).elastic - before;
        changed = 1;
    }
    double quarter = TB_ARKODE_REBUILD_FRACTION * s->skin, disp2 = tb_neighbor_max_disp2(s);
    if (disp2 > 4.0 * quarter * quarter)
        return tb_fail(err, TB_EINVAL, "%s: [run] dt %.6g is too long for arkode: a particle "
                       "moved %.3g (more than skin/4 = %.3g) in one step; use a shorter dt",
                       s->scene.path, s->dt, sqrt(disp2) - quarter, quarter);
    if (disp2 > quarter * quarter) {
        int rc = tb_neighbor_build(s, err);
        if (rc) return rc;
        layout(a);
        N_Vector y = N_VNew_Serial((sunindextype)a->len, a->ctx);
        if (!y) return tb_fail(err, TB_ENOMEM, "out of memory for the ARKODE state");
        N_VDestroy(a->y);
        a->y = y;
        pack(a, a->y);
        /* the step size carries over (hscale 1): only the vector changes */
        int flag = ERKStepResize(a->mem, a->y, 1.0, tb_sim_time(s), NULL, NULL);
        if (flag >= 0 && arm_roots(a)) flag = -1;
        if (flag < 0) return fail_sundials(a, err, "ERKStepResize", flag);
        a->resizes++;
    } else if (changed) {
        pack(a, a->y);
        int flag = ERKStepReset(a->mem, tb_sim_time(s), a->y);
        if (flag < 0) return fail_sundials(a, err, "ERKStepReset", flag);
        a->resets++;
    }
    end_forces(a);
    /* the engine's runtime guards, as after a Verlet step */
    return tb_guard_check(s, s->step_overlap, err);
}

void tb_arkode_get_stats(const tb_arkode *a, tb_arkode_stats *st)
{
    memset(st, 0, sizeof *st);
    ERKStepGetNumSteps(a->mem, &st->steps);
    ERKStepGetNumStepAttempts(a->mem, &st->attempts);
    ERKStepGetNumRhsEvals(a->mem, &st->rhs_evals);
    ERKStepGetLastStep(a->mem, &st->last_h);
    st->resizes = a->resizes;
    st->resets = a->resets;
    st->root_resets = a->root_resets;
}

int tb_arkode_forces(tb_sim *s, tb_error *err)
{
    tb_arkode_opts o = {1e-6, 1e-9, -1};
    tb_arkode *a;
    int rc = tb_arkode_create(&a, s, &o, err);
    if (rc) return rc;
    end_forces(a);
    tb_arkode_free(a);
    return TB_OK;
}

N_Vector tb_arkode_state(tb_arkode *a) { return a->y; }
SUNContext tb_arkode_context(tb_arkode *a) { return a->ctx; }
