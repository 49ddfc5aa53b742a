/* A scene: the validated contents of a scene file (INI, see docs/scene.md).
 * Everything the engine needs to build the initial state and to advance it;
 * the physics part is hashed so that a run refuses a changed model. */
#ifndef TB_SCENE_H
#define TB_SCENE_H

#include <stdint.h>

#include "error.h"

#define TB_MAX_SPECIES 8
#define TB_NAME_MAX 32
#define TB_PATH_MAX 4096

/* [choice] The largest step a run may reach or be asked for: 2^53. The
 * clock is computed in double (the end of revolution k is ceil(k T / dt),
 * the time is step dt): beyond 2^53 consecutive steps are no longer distinct
 * doubles, so the clock could not name every step. It is no limit in
 * practice: 2^53 steps take centuries at any rate this engine reaches. Step
 * targets, step counts and what a scene implies (revolutions, settling) are
 * checked against it in int64 before anything runs (docs/scene.md). */
#define TB_STEP_MAX ((int64_t)1 << 53)

/* [choice] Species diameters within [TB_DIAMETER_MIN, TB_DIAMETER_MAX]: the
 * mass d^3 and the moment of inertia d^5 / 10 stay finite and normal doubles
 * with 50 decades to spare for the forces and energies built from them. */
#define TB_DIAMETER_MIN 1e-50
#define TB_DIAMETER_MAX 1e50

/* [choice] A lower estimate of the memory a particle needs: its state (~190
 * bytes), the force pass's scratch and the neighbour grid's (~260), before
 * any neighbour pair. A fill of more particles than the machine's memory
 * holds at this rate is refused (tb_particles_memory_bound). */
#define TB_PARTICLE_BYTES 450.0
#define TB_PARTICLE_BYTES_TEXT "450"

/* [choice] The neighbour grid's cells (cells of the largest particle's size
 * over the drum's bounding box): at most 2^28. The grid's index (4 bytes a
 * cell, 1 GiB at the bound) is cleared at every list build, every ~20 steps;
 * a grid beyond it costs more than the particles it sorts. */
#define TB_MAX_CELLS ((int64_t)1 << 28)

typedef struct tb_species {
    char name[TB_NAME_MAX];
    double diameter;     /* nominal (largest) diameter d_c */
    double spread;       /* actual diameters uniform in [d_c - spread, d_c] */
    double gamma_s;      /* transverse damping with its own kind */
    double mu;           /* friction coefficient with its own kind */
    double volume_share; /* share of the solid volume (normalised to sum 1) */
} tb_species;

/* [output]: what a run records (docs/output.md). Not physics: not hashed,
 * and it may change between the invocations of a run. Revolution counts
 * apply when omega > 0, step counts for any omega; 0 means "never". */
typedef struct tb_output_spec {
    int64_t profile_every;        /* axial profiles every N revolutions */
    double slice_width;           /* axial slice width (> 0) */
    int64_t frame_every;          /* frames every N revolutions */
    int64_t frame_dense_from, frame_dense_to, frame_dense_every; /* denser frames (every 0: none) */
    int frame_velocities;         /* 1: frames also hold the velocities */
    int64_t profile_every_steps;  /* axial profiles every N steps */
    int64_t frame_every_steps;    /* frames every N steps */
    int compression;              /* TB_COMPRESSION_*: the filter of the output files */
} tb_output_spec;

/* [output] compression: zstd (filter 32015, needs tumbler's plugin to be
 * read elsewhere) or deflate (HDF5's built-in gzip filter, readable by any
 * HDF5). Checkpoints are always zstd. */
enum { TB_COMPRESSION_ZSTD = 0, TB_COMPRESSION_DEFLATE = 1 };

enum { TB_INTEGRATOR_VERLET = 0, TB_INTEGRATOR_ARKODE = 1 };

typedef struct tb_scene {
    char path[TB_PATH_MAX];   /* the file it was read from (for messages) */

    /* [drum] */
    double length, diameter;  /* L, D */
    double omega;             /* rotation rate about +z */
    double gravity;           /* g, along -y */
    int wall_rough;           /* 1: Eq. 2 at the curved wall; 0: Eq. 1 only */
    int end_plates_rough;     /* 1: Eq. 2 at the end plates (co-rotating) */

    /* [contact] */
    double kn, gamma_n, kg;
    double history_reset;     /* |u| beyond this resets u to zero (0.1) */
    int friction_cap_sum;     /* friction_cap: 0 each of Eq. 2's terms bounded by mu |f_n|
                                 (MODEL.md), 1 their sum (the other reading; sensitivity runs) */

    /* [species NAME], in file order; [pair A B] overrides */
    int nspecies;
    tb_species species[TB_MAX_SPECIES];
    double gamma_s_pair[TB_MAX_SPECIES][TB_MAX_SPECIES];
    double mu_pair[TB_MAX_SPECIES][TB_MAX_SPECIES];

    /* [fill]: a lattice (lattice_density > 0) or a CSV file */
    double lattice_density;
    uint64_t seed;
    double initial_speed;
    double grow_time;         /* lattice start: diameters grow over this time */
    char particles_csv[TB_PATH_MAX]; /* resolved against the scene's folder */

    /* [run] */
    int dt_auto;              /* 1: dt chosen from the scene (see dt) */
    double dt;                /* the time step in use (auto resolved) */
    int64_t revolutions;      /* the run's target */
    int damping_predicted;    /* 1: damping terms see the full-step velocity
                                 predicted from the last forces; 0: the
                                 half-step velocity (docs/accuracy.md) */
    int integrator;           /* TB_INTEGRATOR_VERLET (production) or _ARKODE (reference) */
    double rtol, atol;        /* ARKODE's tolerances (unused by Verlet) */

    /* [output] */
    tb_output_spec output;
} tb_scene;

/* Reads and validates `path`. On failure nothing is kept and err names the
 * file, the line and the key. */
int tb_scene_load(const char *path, tb_scene *sc, tb_error *err);

/* The most particles this machine's memory can hold (physical memory /
 * TB_PARTICLE_BYTES), and never more than ids allow (INT32_MAX). */
int64_t tb_particles_memory_bound(void);

/* Index of species `name`, or -1. */
int tb_scene_species_index(const tb_scene *sc, const char *name);

/* Collision time of the lightest pair, and the time step `dt = auto` gives. */
double tb_scene_contact_time(const tb_scene *sc);
double tb_scene_auto_dt(const tb_scene *sc);

/* A hash (hex, 32 chars + NUL) over what decides the physics: everything but
 * [run] revolutions and whatever only says what to record. */
void tb_scene_physics_hash(const tb_scene *sc, char hex[33]);

#endif
