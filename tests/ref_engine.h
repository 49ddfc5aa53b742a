/* Glue for the tests that compare the engine with tests/model_ref.h: a scene
 * and a sim built from a reference system's parameters and initial state,
 * through the engine's public entry points (scene, sim creation, Verlet
 * prepare and step), and the step-by-step comparison of the two. */
#ifndef TB_REF_ENGINE_H
#define TB_REF_ENGINE_H

#include "check.h"
#include "model_ref.h"
#include "scene_fixture.h"

static inline rv ref_from(tb_vec3 a) { return rv_make(a.x, a.y, a.z); }
static inline tb_vec3 ref_to(rv a) { tb_vec3 t = {a.x, a.y, a.z}; return t; }

/* The scene of S: one species, friction gs/mu for every pair and boundary. */
static inline tb_scene ref_scene(const ref_sys *S, double gs, double mu)
{
    tb_scene sc = fixture_scene(S->L, 2.0 * S->R, S->Omega, S->g, S->dt);
    fixture_friction(&sc, gs, mu);
    sc.kn = S->kn;
    sc.gamma_n = S->gamma_n;
    sc.kg = S->kg;
    sc.history_reset = S->reset;
    sc.wall_rough = S->wall_rough;
    sc.end_plates_rough = S->plates_rough;
    sc.damping_predicted = S->predicted;
    sc.friction_cap_sum = S->cap_sum;
    return sc;
}

/* A sim with S's particles; scalar: the tests-only switch to the scalar
 * pair kernel (sim.h), else the kernel the scene selects. */
static inline int ref_engine_sim(tb_sim *s, const tb_scene *sc, const ref_sys *S, int scalar)
{
    if (fixture_sim(s, sc, S->n, S->d[0])) return -1;
    for (int p = 0; p < S->n; p++) {
        s->diameter[p] = s->dcontact[p] = S->d[p];
        s->pos[p] = ref_to(S->r[p]);
        s->vel[p] = ref_to(S->v[p]);
        s->omega[p] = ref_to(S->w[p]);
    }
    tb_sim_set_masses(s);
    s->pairs_scalar = scalar;
    return fixture_start(s);
}

/* Largest deviations of the engine from the reference over a run, each
 * relative to the scale of its quantity. */
typedef struct ref_dev {
    double pos, vel, spin, force, torque;
} ref_dev;

static inline double ref_dist(tb_vec3 a, rv b) { return rv_norm(rv_minus(ref_from(a), b)); }

/* Deviations now; vs, ws, fs, ts: the velocity, spin, force, torque scales. */
static inline ref_dev ref_compare(const tb_sim *s, const ref_sys *S, double vs, double ws, double fs,
                                  double ts)
{
    ref_dev d = {0, 0, 0, 0, 0};
    for (int p = 0; p < S->n; p++) {
        d.pos = fmax(d.pos, ref_dist(s->pos[p], S->r[p]) / S->d[p]);
        d.vel = fmax(d.vel, ref_dist(s->vel[p], S->v[p]) / vs);
        d.spin = fmax(d.spin, ref_dist(s->omega[p], S->w[p]) / ws);
        d.force = fmax(d.force, ref_dist(s->force[p], S->f[p]) / fs);
        d.torque = fmax(d.torque, ref_dist(s->torque[p], S->tau[p]) / ts);
    }
    return d;
}

static inline void ref_dev_max(ref_dev *acc, ref_dev d)
{
    acc->pos = fmax(acc->pos, d.pos);
    acc->vel = fmax(acc->vel, d.vel);
    acc->spin = fmax(acc->spin, d.spin);
    acc->force = fmax(acc->force, d.force);
    acc->torque = fmax(acc->torque, d.torque);
}

static inline double ref_dev_worst(ref_dev d)
{
    return fmax(fmax(fmax(d.pos, d.vel), fmax(d.spin, d.force)), d.torque);
}

#endif
