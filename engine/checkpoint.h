/* Checkpoints: one HDF5 file per checkpoint under RUNDIR/checkpoints/,
 * written to a temporary name, fsync'd, renamed, the folder fsync'd.
 * Layout in docs/checkpoint.md. */
#ifndef TB_CHECKPOINT_H
#define TB_CHECKPOINT_H

#include <stddef.h>

#include "sim.h"

#define TB_CHECKPOINT_FORMAT 1

/* Writes the checkpoint of s at its current step; returns its path in
 * path_out (may be NULL). The history table is taken from s->pairs: the
 * entries whose u is non-zero, as (id_i, id_j, u). */
int tb_checkpoint_write(const tb_sim *s, const char *rundir, char *path_out,
                        size_t path_len, tb_error *err);

/* Reads the newest checkpoint of rundir into s, for the scene sc (already
 * loaded from RUNDIR/scene.ini): refuses a checkpoint whose physics hash
 * differs from sc's, a wrong format version, or one whose stored state hash
 * does not match its contents. Leaves the history table in s->pairs
 * (n entries, i < j by index, sorted, u set) for the first list build.
 * Warns on stderr when the build differs from this one. */
int tb_checkpoint_read_latest(tb_sim *s, const char *rundir, const tb_scene *sc,
                              char *path_out, size_t path_len, tb_error *err);

/* What this binary records as its build: version, compiler, flags. */
const char *tb_build_string(void);

#endif
