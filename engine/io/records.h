/* The machine-readable records of the command line, written with json.h:
 * `info --json` (the newest checkpoint's state and the scene's values) and
 * the closing record of `advance --json`. Key names and meanings are a
 * contract: docs/json.md. */
#ifndef TB_RECORDS_H
#define TB_RECORDS_H

#include <stdio.h>

#include "advance.h"
#include "sim.h"

/* Bumped when a key changes meaning or goes; new keys do not bump it. */
#define TB_RECORD_FORMAT_VERSION 1

/* What built this binary (tb_build_info.h, generated at build time). */
typedef struct tb_build_id {
    const char *version, *commit;
} tb_build_id;

/* One line: the state of s (read from checkpoint in rundir) under scene sc,
 * with its energies e and state hash. 0, or -1 if f failed. */
int tb_record_info(FILE *f, const tb_build_id *b, const char *rundir, const char *checkpoint,
                   const tb_scene *sc, const tb_sim *s, const tb_energy *e, const char *state_hash);

typedef struct tb_advance_record {
    const char *outcome;          /* advanced, stopped, nothing-to-do, busy, refused, failed */
    int exit_status;
    const char *error;            /* the message on stderr, NULL if none */
    const char *rundir;
    const char *option;           /* --to-rev, --revs, --to-step, --steps */
    int64_t value;
    const char *checkpoint_from;  /* the checkpoint it started from (NULL: none read) */
    const char *checkpoint;       /* the one it wrote last (NULL: none) */
    const tb_scene *sc;           /* NULL: the run was not opened */
    const tb_sim *s;
    int64_t step_from;
    int64_t target_step;          /* < 0: no target (the request was refused) */
    const tb_advance_report *rep; /* NULL: no step was taken */
} tb_advance_record;

int tb_record_advance(FILE *f, const tb_build_id *b, const tb_advance_record *r);

#endif
