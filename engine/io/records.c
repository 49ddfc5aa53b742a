#include "records.h"

#include <math.h>
#include <string.h>

#include "json.h"

static void build_id(tb_json *j, const char *format, const tb_build_id *b)
{
    tb_json_str(j, "format", format);
    tb_json_int(j, "format_version", TB_RECORD_FORMAT_VERSION);
    tb_json_object(j, "engine");
    tb_json_str(j, "version", b->version);
    tb_json_str(j, "commit", b->commit);
    tb_json_end(j);
}

/* Revolutions at a step: exact (step dt omega / 2 pi), null if the drum
 * does not turn. */
static void revolutions_at(tb_json *j, const char *key, const tb_sim *s, int64_t step)
{
    if (s->scene.omega > 0.0) tb_json_num(j, key, (double)step * s->dt * s->scene.omega / (2.0 * M_PI));
    else tb_json_null(j, key);
}

/* Completed revolutions at a step (the end of revolution k is step
 * ceil(k T / dt)), null if the drum does not turn. */
static void revolutions_done_at(tb_json *j, const char *key, const tb_sim *s, int64_t step)
{
    if (s->scene.omega > 0.0) tb_json_int(j, key, tb_sim_revs_done_at(s, step));
    else tb_json_null(j, key);
}

static void energies(tb_json *j, const char *key, const tb_energy *e)
{
    tb_json_object(j, key);
    tb_json_num(j, "kinetic", e->kinetic);
    tb_json_num(j, "rotational", e->rotational);
    tb_json_num(j, "potential", e->potential);
    tb_json_num(j, "elastic", e->elastic);
    tb_json_end(j);
}

/* The scene's values, by section and key as in scene.ini (docs/scene.md),
 * defaults resolved; species and pairs in file order. */
static void scene_values(tb_json *j, const tb_scene *sc)
{
    char hash[33];
    tb_scene_physics_hash(sc, hash);
    tb_json_object(j, "scene");
    tb_json_str(j, "file", sc->path);
    tb_json_str(j, "physics_hash", hash);

    tb_json_object(j, "drum");
    tb_json_num(j, "length", sc->length);
    tb_json_num(j, "diameter", sc->diameter);
    tb_json_num(j, "omega", sc->omega);
    tb_json_num(j, "gravity", sc->gravity);
    tb_json_str(j, "wall", sc->wall_rough ? "rough" : "smooth");
    tb_json_str(j, "end_plates", sc->end_plates_rough ? "rough" : "smooth");
    tb_json_end(j);

    tb_json_object(j, "contact");
    tb_json_num(j, "kn", sc->kn);
    tb_json_num(j, "gamma_n", sc->gamma_n);
    tb_json_num(j, "kg", sc->kg);
    tb_json_num(j, "history_reset", sc->history_reset);
    tb_json_str(j, "friction_cap", sc->friction_cap_sum ? "sum" : "each");
    tb_json_end(j);

    tb_json_array(j, "species");
    for (int c = 0; c < sc->nspecies; c++) {
        const tb_species *sp = &sc->species[c];
        tb_json_object(j, NULL);
        tb_json_str(j, "name", sp->name);
        tb_json_num(j, "diameter", sp->diameter);
        tb_json_num(j, "spread", sp->spread);
        tb_json_num(j, "gamma_s", sp->gamma_s);
        tb_json_num(j, "mu", sp->mu);
        tb_json_num(j, "volume_share", sp->volume_share);
        tb_json_end(j);
    }
    tb_json_end(j);
    /* every unordered pair of species, [pair A B] overrides applied */
    tb_json_array(j, "pairs");
    for (int a = 0; a < sc->nspecies; a++)
        for (int b = a; b < sc->nspecies; b++) {
            tb_json_object(j, NULL);
            tb_json_array(j, "species");
            tb_json_str(j, NULL, sc->species[a].name);
            tb_json_str(j, NULL, sc->species[b].name);
            tb_json_end(j);
            tb_json_num(j, "gamma_s", sc->gamma_s_pair[a][b]);
            tb_json_num(j, "mu", sc->mu_pair[a][b]);
            tb_json_end(j);
        }
    tb_json_end(j);

    tb_json_object(j, "fill");
    if (sc->particles_csv[0]) {
        tb_json_null(j, "lattice_density");
        tb_json_str(j, "particles", sc->particles_csv);
    } else {
        tb_json_num(j, "lattice_density", sc->lattice_density);
        tb_json_null(j, "particles");
    }
    tb_json_uint(j, "seed", sc->seed);
    tb_json_num(j, "initial_speed", sc->initial_speed);
    tb_json_num(j, "grow_time", sc->grow_time);
    tb_json_end(j);

    tb_json_object(j, "run");
    tb_json_int(j, "revolutions", sc->revolutions);
    tb_json_num(j, "dt", sc->dt);
    tb_json_bool(j, "dt_auto", sc->dt_auto);
    tb_json_str(j, "damping_velocity", sc->damping_predicted ? "predicted" : "half");
    tb_json_str(j, "integrator", sc->integrator == TB_INTEGRATOR_ARKODE ? "arkode" : "verlet");
    tb_json_num(j, "rtol", sc->rtol);
    tb_json_num(j, "atol", sc->atol);
    tb_json_end(j);

    const tb_output_spec *o = &sc->output;
    tb_json_object(j, "output");
    tb_json_int(j, "profile_every", o->profile_every);
    tb_json_num(j, "slice_width", o->slice_width);
    tb_json_int(j, "frame_every", o->frame_every);
    tb_json_int(j, "frame_dense_from", o->frame_dense_from);
    tb_json_int(j, "frame_dense_to", o->frame_dense_to);
    tb_json_int(j, "frame_dense_every", o->frame_dense_every);
    tb_json_bool(j, "frame_velocities", o->frame_velocities);
    tb_json_int(j, "profile_every_steps", o->profile_every_steps);
    tb_json_int(j, "frame_every_steps", o->frame_every_steps);
    tb_json_end(j);

    tb_json_end(j);
}

int tb_record_info(FILE *f, const tb_build_id *b, const char *rundir, const char *checkpoint,
                   const tb_scene *sc, const tb_sim *s, const tb_energy *e, const char *state_hash)
{
    tb_json j;
    tb_json_begin(&j, f);
    build_id(&j, "tumbler-info", b);
    tb_json_str(&j, "rundir", rundir);
    tb_json_str(&j, "checkpoint", checkpoint);
    tb_json_int(&j, "step", s->step);
    tb_json_num(&j, "time", tb_sim_time(s));
    tb_json_num(&j, "dt", s->dt);
    revolutions_at(&j, "revolutions", s, s->step);
    revolutions_done_at(&j, "revolutions_done", s, s->step);
    tb_json_int(&j, "revolutions_target", sc->revolutions);
    if (sc->omega > 0.0) {
        tb_json_num(&j, "revolution_period", 2.0 * M_PI / sc->omega);
        tb_json_int(&j, "target_step", tb_sim_rev_end_step(s, sc->revolutions));
    } else {
        tb_json_null(&j, "revolution_period");
        tb_json_null(&j, "target_step");
    }
    tb_json_int(&j, "settling_until_step", s->grow_steps);
    int64_t count[TB_MAX_SPECIES] = {0};
    for (int64_t p = 0; p < s->n; p++) count[s->species[p]]++;
    tb_json_int(&j, "n", s->n);
    tb_json_array(&j, "species");
    for (int c = 0; c < sc->nspecies; c++) {
        tb_json_object(&j, NULL);
        tb_json_str(&j, "name", sc->species[c].name);
        tb_json_int(&j, "count", count[c]);
        tb_json_end(&j);
    }
    tb_json_end(&j);
    energies(&j, "energy", e);
    tb_json_str(&j, "state_hash", state_hash);
    scene_values(&j, sc);
    return tb_json_finish(&j);
}

static double energy_total(const tb_energy *e)
{
    return e->kinetic + e->rotational + e->potential + e->elastic;
}

int tb_record_advance(FILE *f, const tb_build_id *b, const tb_advance_record *r)
{
    tb_json j;
    tb_json_begin(&j, f);
    build_id(&j, "tumbler-advance", b);
    tb_json_str(&j, "outcome", r->outcome);
    tb_json_int(&j, "exit_status", r->exit_status);
    tb_json_str(&j, "error", r->error);
    const tb_advance_report *rep = r->rep;
    tb_json_str(&j, "stop_reason", rep && rep->stopped == TB_STOP_SIGNAL ? "signal"
                                   : rep && rep->stopped == TB_STOP_WALL ? "max-wall" : NULL);
    tb_json_str(&j, "rundir", r->rundir);
    tb_json_object(&j, "request");
    tb_json_str(&j, "option", r->option);
    tb_json_int(&j, "value", r->value);
    tb_json_end(&j);
    tb_json_str(&j, "checkpoint_from", r->checkpoint_from);
    tb_json_str(&j, "checkpoint", r->checkpoint);
    const tb_sim *s = r->sc ? r->s : NULL;
    if (s) {
        int64_t to = rep ? rep->step1 : r->step_from;
        tb_json_int(&j, "n", s->n);
        tb_json_int(&j, "step_from", r->step_from);
        tb_json_int(&j, "step_to", to);
        if (r->target_step >= 0) tb_json_int(&j, "target_step", r->target_step);
        else tb_json_null(&j, "target_step");
        revolutions_at(&j, "revolutions_from", s, r->step_from);
        revolutions_at(&j, "revolutions_to", s, to);
        revolutions_done_at(&j, "revolutions_done_from", s, r->step_from);
        revolutions_done_at(&j, "revolutions_done_to", s, to);
        if (r->target_step >= 0) revolutions_at(&j, "target_revolutions", s, r->target_step);
        else tb_json_null(&j, "target_revolutions");
        tb_json_int(&j, "scene_revolutions", r->sc->revolutions);
    } else {
        static const char *const none[] = {"n", "step_from", "step_to", "target_step",
                                           "revolutions_from", "revolutions_to",
                                           "revolutions_done_from", "revolutions_done_to",
                                           "target_revolutions", "scene_revolutions"};
        for (size_t k = 0; k < sizeof none / sizeof none[0]; k++) tb_json_null(&j, none[k]);
    }
    if (rep) {
        tb_json_int(&j, "steps", rep->step1 - rep->step0);
        tb_json_num(&j, "wall_seconds", rep->wall_seconds);
        tb_json_num(&j, "write_seconds", rep->write_seconds);
        tb_json_int(&j, "checkpoints_written", rep->writes);
        tb_json_int(&j, "intermediate_checkpoints", rep->intermediate_checkpoints);
        tb_json_num(&j, "particle_steps_per_second", rep->particle_steps_per_second);
        tb_json_int(&j, "threads", rep->threads);
        tb_json_int(&j, "steps_fewer_threads", rep->steps_fewer_threads);
        tb_json_int(&j, "list_builds", rep->builds);
        tb_json_num(&j, "max_overlap", rep->max_overlap);
        tb_json_object(&j, "energy_balance");
        tb_json_num(&j, "residual", rep->residual);
        tb_json_num(&j, "delta", energy_total(&rep->e1) - energy_total(&rep->e0));
        tb_json_num(&j, "wall_work", rep->work_wall);
        tb_json_num(&j, "dissipated", rep->dissipated);
        tb_json_num(&j, "growth", rep->work_growth);
        tb_json_num(&j, "scale", rep->scale);
        energies(&j, "start", &rep->e0);
        energies(&j, "end", &rep->e1);
        tb_json_end(&j);
    } else {
        tb_json_int(&j, "steps", 0);
        static const char *const none[] = {"wall_seconds", "write_seconds", "checkpoints_written",
                                           "intermediate_checkpoints", "particle_steps_per_second",
                                           "threads", "steps_fewer_threads", "list_builds", "max_overlap",
                                           "energy_balance"};
        for (size_t k = 0; k < sizeof none / sizeof none[0]; k++) tb_json_null(&j, none[k]);
    }
    return tb_json_finish(&j);
}
