/* The accuracy study (docs/accuracy.md): shared pieces of its programs. A
 * "method" is one integrator setting to measure: Verlet with one of the two
 * damping velocities at dt = t_c / fraction, or ARKODE with one embedded
 * pair at one tolerance. */
#ifndef TB_STUDY_H
#define TB_STUDY_H

#include <stdio.h>

#include "arkode.h"
#include "sim.h"

enum { M_VERLET_HALF, M_VERLET_PRED, M_ARKODE };

typedef struct study_method {
    int kind;
    double fraction;     /* Verlet: dt = t_c / fraction */
    double rtol;         /* ARKODE (atol = 1e-3 rtol) */
    int table;           /* ARKODE: an ARKODE_ERKTableID */
    char label[32];      /* "verlet-half", "verlet-pred", "arkode-DP5(4)", ... */
} study_method;

/* The methods every problem runs: both Verlet variants over fractions 5..200,
 * and ARKODE's pairs over tolerances 1e-3..1e-10. */
int study_methods(study_method *out, int max, int with_arkode);

/* Tables of the ARKODE pairs compared, and their names. */
extern const int study_tables[];
extern const char *const study_table_names[];
extern const int study_ntables;

/* Process CPU seconds. */
double study_cpu(void);

/* Prepares s and starts the integrator a method asks for (*ark NULL for
 * Verlet), after setting the damping variant; fresh: s has no forces yet
 * (a checkpointed state has them). Then one step of it. */
int study_start(tb_sim *s, const study_method *m, int fresh, tb_arkode **ark, tb_error *err);
int study_step(tb_sim *s, tb_arkode *ark, tb_error *err);

/* A scene of the paper's contact law (MODEL.md) for in-code problems. */
tb_scene study_scene(double length, double diameter, double omega, double g, double dt);

/* Problems: each writes one CSV (header first) to out. */
int study_headon(FILE *out, double kn);
int study_oblique(FILE *out);
int study_stiff(FILE *out);
int study_drum(FILE *out_short, FILE *out_long, const char *scene_path, const char *scratch,
               double window_revs);

/* Work-precision plot: columns xcol (cost) against ycol (error) of a study
 * CSV, one series per method label. */
int study_plot(const char *csv, const char *png, const char *xcol, const char *ycol,
               const char *title, const char *ylabel);

#endif
