/* The report (report.c): every product of a run, each run as a child
 * process (report_run.c), gathered into one HTML page (report_html.c). */
#ifndef AN_REPORT_H
#define AN_REPORT_H

#include <stdio.h>

#define RP_MAX_ARGS 12
#define RP_MAX_FILES 16

typedef struct {
    char name[64];              /* section id and output prefix: "render-top" */
    char title[128];
    char caption[768];
    int argc;                   /* the command after the binary's name */
    char argv[RP_MAX_ARGS][4200];
    const char *not_run;        /* why it was not run (NULL: it was, or will be) */
    int skipped;                /* not run, and that is no failure (merge without an event) */

    int ran, status, signal;    /* exit status; signal if it was killed */
    double seconds;             /* wall time */
    char *out, *err;            /* its stdout and stderr (the first 256 kB) */
    int nfiles;
    char files[RP_MAX_FILES][1024];   /* its `wrote PATH` lines, relative to the report folder */
} rp_product;

void rp_product_arg(rp_product *p, const char *arg);
/* Runs exe with p's arguments in folder dir, stdout and stderr to
 * dir/logs/NAME.{stdout,stderr}. Returns 0 (p->status etc. set) or -1 if
 * it could not be started (message on stderr). */
int rp_product_run(rp_product *p, const char *exe, const char *dir);
int rp_product_ok(const rp_product *p);
void rp_product_free(rp_product *p);
/* snprintf that truncates silently: names and captions bounded on purpose. */
void rp_format(char *buf, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* mkdir -p; 0 or -1 (errno set). */
int rp_mkdir(const char *path);

/* What the page says about the run itself: from the engine's record of it
 * (report.c runs `tumbler info --json`) and from its output. */
typedef struct {
    char rundir[4096];          /* absolute */
    char scene_path[4200];
    char *scene_text;           /* RUNDIR/scene.ini, NULL if unreadable */
    char readerr[512];          /* why run.h5 could not be read ("" if it could) */
    int nspecies;
    char species[16][32];
    long long count[16], nparticles;
    double length, diameter, omega;
    double rev_reached, target_revs;   /* < 0: unknown */
    long long step_reached;
    long long nprofiles, nframes;
    int has_health;             /* run.h5 has the energy residual and overlap series
                                   (observables/energy_residual, max_overlap): another
                                   code's file may not */
    double last_frame_rev;      /* < 0: no frame */
    double length_mm;           /* the MD length unit in mm (report --length-mm); 0: MD units only */
    /* from the engine's `tumbler info --json RUNDIR` (docs/json.md): when
     * has_engine and run.h5 is readable, N per species, the drum and the
     * target above are the engine's */
    int has_engine;
    char engine_note[640];      /* why there is no record ("" if there is) */
    char engine_cmd[4400];      /* the command that gave it */
    char engine_build[160];     /* the engine's version and commit */
    char checkpoint[4200], state_hash[48];
    long long ck_step, ck_revs_done;   /* ck_revs_done < 0: the drum does not turn */
    double ck_revs;
} rp_identity;

/* The page; merge_events < 0: unknown. Returns 0 or -1 (errno set) if it cannot be written. */
int rp_html_write(FILE *f, const rp_identity *id, const char *exe, const char *dir,
                  rp_product *products, int n, int merge_events);
/* Shell-quotes s into buf (single quotes where needed). */
void rp_shell_quote(const char *s, char *buf, size_t n);

#endif
