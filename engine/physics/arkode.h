/* The SUNDIALS ARKODE (ERKStep) integrator: an adaptive explicit Runge-Kutta
 * reference for small scenes, with the same contact law as Verlet
 * (tb_contact_eval) and the transverse histories u integrated as part of the
 * ODE state (du/dt = v^s while in contact).
 *
 * One engine step of dt is one sampling interval: ERKStep integrates from
 * t = step dt to (step+1) dt with its own adaptive steps (never across the
 * interval's end). A history reaching |u| = history_reset, or whose
 * contact ends, is found by ERKStep's root finding and reset where that
 * happens; the other discrete parts of the model are applied at the
 * interval's end: the settling growth, and a neighbour-list rebuild after
 * which the problem is resized (ERKStepResize) with u carried for the
 * surviving pairs. docs/accuracy.md measures what this costs
 * against a smaller interval. */
#ifndef TB_ARKODE_H
#define TB_ARKODE_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_nvector.h>

#include "sim.h"

typedef struct tb_arkode tb_arkode;

typedef struct tb_arkode_opts {
    double rtol, atol;
    int table;            /* an ARKODE_ERKTableID; < 0: the default (docs/accuracy.md) */
} tb_arkode_opts;

/* The options a scene gives ([run] rtol, atol; the default pair). */
tb_arkode_opts tb_arkode_scene_opts(const tb_scene *sc);

/* Starts the integrator at s's current step; s must be prepared
 * (tb_verlet_prepare: contact diameters and neighbour list). */
int tb_arkode_create(tb_arkode **out, tb_sim *s, const tb_arkode_opts *opts, tb_error *err);

/* One sampling interval (an engine step of s->dt). Leaves s holding the state
 * at the new step, force and torque evaluated there, and the energy
 * accumulators updated. Fails with TB_EBLOWUP (step, particle, quantity in
 * err) when ERKStep fails, on NaN/Inf, a runaway overlap or an escape. */
int tb_arkode_step(tb_arkode *a, tb_sim *s, tb_error *err);

void tb_arkode_free(tb_arkode *a);

typedef struct tb_arkode_stats {
    long steps;           /* ERKStep steps taken (accepted) */
    long attempts;        /* steps attempted (accepted + rejected) */
    long rhs_evals;       /* right-hand side evaluations by ERKStep */
    long resizes;         /* problem resizes after a list rebuild */
    long resets;          /* restarts at an interval's end after a discrete change */
    long root_resets;     /* restarts inside an interval at a located reset (|u| or separation) */
    double last_h;        /* the last internal step size */
} tb_arkode_stats;

void tb_arkode_get_stats(const tb_arkode *a, tb_arkode_stats *st);

/* Force and torque at s's current state evaluated by the ARKODE right-hand
 * side (into s->force, s->torque): the check that both integrators see one
 * physics. */
int tb_arkode_forces(tb_sim *s, tb_error *err);

/* The ODE behind the integrator, for other SUNDIALS steppers (the implicit
 * measurement in bench/accuracy): an ARKRhsFn-compatible function with its
 * user data, and the state vector (an N_Vector) it is defined on. */
int tb_arkode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user_data);
N_Vector tb_arkode_state(tb_arkode *a);
SUNContext tb_arkode_context(tb_arkode *a);

#endif
