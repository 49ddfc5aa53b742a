/* The one simulation state. Everything that decides the future of a run is
 * in here and in the checkpoint (see docs/checkpoint.md); everything else
 * (neighbour lists, cells, per-pair force slots, diagnostics) is derived and
 * rebuilt after a restart without changing a single bit of the trajectory. */
#ifndef TB_SIM_H
#define TB_SIM_H

#include <stdint.h>

#include "scene.h"
#include "vec3.h"

/* Loops over fewer particles than this run on one thread: for a handful of
 * particles the threads cost more than they bring. Results do not depend on
 * it (nor on the thread count). */
#define TB_PARALLEL_MIN 256

/* The most threads a force pass shares its particles among. */
#define TB_MAX_SHARES 256

/* Neighbour list of pairs i < j (by particle index) within d_ij + skin,
 * sorted by (i, j). Each entry carries the contact history u_ij of MODEL.md;
 * entries not in contact hold u = 0 (history resets on separation). */
/* contact[k]: apart (out[k] not written), touching (out[k] whole), or
 * separated in this step with its history's spring energy dropped (only
 * out[k].diss). */
enum { TB_APART = 0, TB_TOUCH = 1, TB_SEPARATED = 2 };

typedef struct tb_pairlist {
    int64_t n, cap;
    int32_t *i, *j;
    tb_vec3 *u;          /* transverse history u_ij (NULL when not kept) */
    /* what each entry was in the last force pass (contact[k]; TB_TOUCH
     * wherever u[k] is held: the list build sets it so, the force pass
     * keeps it so and looks for a history to reset only there); the slot
     * out[k] holds the results of a pair whose particles lie in two
     * threads' shares (forces.c), added by the second after a barrier */
    uint8_t *contact;    /* TB_APART, TB_TOUCH, TB_SEPARATED */
    struct tb_pair_out *out;   /* the slots (physics/pair_contact.h) */
    /* the force pass's lists of the entries whose j lies beyond their i's
     * thread share (forces.c): thread t's at beyond + istart[its first
     * particle], room for cap entries in all */
    int64_t *beyond;
    /* istart[i] .. istart[i+1]-1: the entries of i, kept by the build for
     * the next one (its merge-join of the histories); istart_n: the n it
     * was built for, -1 when the list came from elsewhere (a checkpoint) */
    int64_t *istart;
    int64_t istart_n;
} tb_pairlist;

/* One cell grid: cubic cells of edge size over the drum's bounding box
 * (origin at its low corner), holding the particles of one size class in
 * cell order; reach[c]: how many cells on each side a particle of class c
 * scans to find every partner here within d_ij + skin. */
typedef struct tb_cell_grid {
    int n[3];
    double size, origin[3];
    int reach[2];
    int32_t *start;               /* n[0] n[1] n[2] + 1 offsets into items */
    int32_t *items;               /* particle indices, cell by cell, each cell in index order */
    double *xyzd;                 /* x, y, z, d of items[q] at 4q (the scan reads these) */
} tb_cell_grid;

typedef struct tb_sim {
    tb_scene scene;

    /* particles, indexed 0..n-1; id is the permanent label */
    int64_t n;
    int32_t *id;
    int32_t *species;
    double *diameter;     /* final (actual) diameter */
    double *dcontact;     /* diameter used in contacts: grows during settling */
    double *mass, *inv_mass, *inv_inertia;
    tb_vec3 *pos, *vel, *omega;   /* omega: angular velocity */
    tb_vec3 *force, *torque;      /* at the current step (needed by Verlet) */
    /* velocities the damping terms see in a force pass: NULL = the half-step
     * vel/omega themselves; else the full-step ones predicted from the last
     * forces (verlet.c; derived, never checkpointed) */
    tb_vec3 *vel_damp, *omega_damp;
    tb_vec3 *wall_u;              /* history with the curved wall (or NULL) */
    tb_vec3 *plate_u[2];          /* histories with the plates z=0, z=L (or NULL) */

    /* time */
    int64_t step;
    double dt;
    double grow_scale0;           /* diameters start at this fraction (lattice) */
    int64_t grow_steps;           /* and reach 1 at this step */

    /* random numbers (xoshiro256**), used only at creation today but kept */
    uint64_t rng[4];

    /* switches derived from the scene (what the hot loop may leave out) */
    int has_transverse;   /* some gamma_s or mu*k_g term can be non-zero */
    int has_history;      /* k_g > 0 and some mu > 0: u is kept */
    int pairs_scalar;     /* tests only: the scalar pair kernel even where the
                             lane kernel applies (pair_lanes.h); same bits */

    /* derived structures */
    double skin;
    tb_pairlist pairs;
    tb_pairlist pairs_prev;       /* the previous list, reused at each build */
    tb_vec3 *pos_at_build;        /* positions at the last list build */
    int64_t builds;               /* neighbour-list builds this invocation */
    /* cell grids over the drum's bounding box, one per size class
     * (neighbor.c): the big particles in cells sized for them, the others
     * in smaller cells, so that a small particle scans fewer candidates */
    int ngrids;
    double class_split;           /* with 2 grids: diameters above it are in grid 1 */
    tb_cell_grid grid[2];
    int64_t *pair_count;          /* per-particle scratch for list builds */
    int32_t *nb_scratch;          /* partners found by the build's scan, nb_stride each */
    int64_t nb_stride;
    int32_t *nb_qpos;             /* each particle's place among its grid's items */
    int32_t *nb_found, *nb_fill;  /* per particle: partners its scan found; a row's entries written */
    /* per-particle sums of the force pass's pairs (physics/pair_contact.h)
     * and its diagnostics */
    struct tb_pair_sum *pair_sum;
    /* the force pass's thread shares: first particle, entries listed in
     * pairs.beyond (forces.c) */
    int64_t share_start[TB_MAX_SHARES], beyond_n[TB_MAX_SHARES];
    double share_over[TB_MAX_SHARES];   /* the largest overlap in each share */
    int64_t share_over_at[TB_MAX_SHARES]; /* the share's first particle with it */
    double *block_sums;           /* tb_det_sum's blocks of p_diss and p_work */
    double *p_diss, *p_work;       /* of the particles in tb_det_sum blocks that straddle two shares */
    double dmax;                  /* largest final diameter */
    int nthreads_used;            /* threads that really ran the last parallel pass */

    /* energy balance, accumulated since step 0 (diagnostics: checkpointed,
     * not part of the state hash; an invocation reports differences) */
    double work_wall;     /* work done on the particles by the moving wall */
    double work_growth;   /* elastic work done by growing the diameters */
    double dissipated;    /* damping + sliding + dropped spring energy */
    double max_overlap;   /* largest overlap / d_ij since the output's last per-revolution
                           * sample (output.c resets it there; checkpointed) */
    double step_overlap;  /* largest overlap / d_ij of the last step */
    int64_t step_overlap_at;  /* the first particle (index) with it */

    /* the per-revolution series' reference (output.c): the energy total and
     * the accumulators at the previous revolution end, so that the residual
     * of a revolution spans it whole across restarts (checkpointed with the
     * accumulators in /diagnostics; not part of the state hash) */
    struct {
        int valid;        /* 0: not taken yet (take it at the current state) */
        int64_t step;
        double energy, work_wall, work_growth, dissipated;
    } sample_ref;

    /* the runtime guard's energy windows (guard.c): the energy total and the
     * accumulators at the last few checks, oldest first overwritten.
     * Derived: not checkpointed; an invocation's windows start at its first
     * check. */
    struct tb_guard_ref {
        int64_t step;
        double energy, work_wall, work_growth, dissipated;
    } guard_ref[16];
    int64_t guard_nref;   /* checks recorded this invocation (ring index: mod the window) */

    /* segment files of recorded output, in step order (see output.h) */
    struct tb_segment *segments;
    int64_t nsegments, segcap;
} tb_sim;

/* One segment file of recorded samples: RUNDIR/output/NAME holds the samples
 * taken at steps first_step..last_step (inclusive; the segment covers the
 * steps after the previous checkpoint up to its own). checksum: XXH3-128 hex
 * over its datasets' contents. */
typedef struct tb_segment {
    char name[64];
    int64_t first_step, last_step;
    char checksum[33];
} tb_segment;

typedef struct tb_energy {
    double kinetic, rotational, potential, elastic;
} tb_energy;

/* Lifecycle */
int tb_sim_create(tb_sim *s, const tb_scene *sc, int64_t n, tb_error *err); /* allocates */
void tb_sim_free(tb_sim *s);

/* The step at which revolution k ends: ceil(k T / dt), a function of k alone
 * and non-decreasing in it. INT64_MAX (a step never reached) where that is
 * beyond int64 or undefined (omega = 0, k > 0); 0 for k <= 0. */
int64_t tb_sim_rev_end_step(const tb_sim *s, int64_t k);
/* Completed revolutions at the current step: the largest k whose end step
 * has been reached (0 when the drum does not turn). */
int64_t tb_sim_revs_done(const tb_sim *s);
/* The same at any step (0 for step < 1). */
int64_t tb_sim_revs_done_at(const tb_sim *s, int64_t step);

/* The clock of a loaded state against TB_STEP_MAX: its step, its settling
 * steps, and (the drum turning) a revolution of at least one and at most
 * TB_STEP_MAX steps of its own dt, which a checkpoint may hold rather than
 * the scene's. TB_EINVAL naming what is out of range. */
int tb_sim_check_clock(const tb_sim *s, tb_error *err);

/* What `tumbler advance` is asked for: --to-rev K, --revs N, --to-step S,
 * --steps N. */
enum { TB_TARGET_TO_REV, TB_TARGET_REVS, TB_TARGET_TO_STEP, TB_TARGET_STEPS };
/* The step request `mode` with `value` (>= 0) ends at, computed in int64.
 * TB_EINVAL, with err naming the option and the bound, when it lies beyond
 * TB_STEP_MAX (or revolutions are asked of a drum that does not turn); a
 * target at or before the current step is returned as it is. */
int tb_sim_target_step(const tb_sim *s, int mode, int64_t value, int64_t *target, tb_error *err);
double tb_sim_time(const tb_sim *s);

#endif
