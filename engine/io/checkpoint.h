/* Checkpoints: one HDF5 file per checkpoint under RUNDIR/checkpoints/,
 * written to a temporary name, fsync'd, renamed, the folder fsync'd.
 * Layout in docs/checkpoint.md. */
#ifndef TB_CHECKPOINT_H
#define TB_CHECKPOINT_H

#include <stddef.h>

#include "sim.h"

#define TB_CHECKPOINT_FORMAT 1

/* Writes the checkpoint of s at its current step; returns its path in
 * path_out (may be NULL). The file is built in memory and read back
 * (tb_checkpoint_read_image) before anything reaches the disk: a state
 * hash differing from s's is an I/O error and no checkpoint is touched. The history table is taken from s->pairs: the
 * entries whose u is non-zero, as (id_i, id_j, u). */
int tb_checkpoint_write(const tb_sim *s, const char *rundir, char *path_out,
                        size_t path_len, tb_error *err);

/* Reads the newest checkpoint of rundir into s, for the scene sc (already
 * loaded from RUNDIR/scene.ini): refuses a checkpoint whose physics hash
 * differs from sc's, a wrong format version, or one whose stored state hash
 * does not match its contents. Leaves the history table in s->pairs
 * (n entries, i < j by index, sorted, u set) for the first list build.
 * Refuses a checkpoint whose recorded step differs from the step its file
 * name gives. Warns on stderr when the build differs from this one. s is
 * zeroed first, so tb_sim_free(s) is safe whatever the result.
 *
 * Both readers apply the same checks (one code path), and bound every
 * count read from the file by the file's size before allocating. */
int tb_checkpoint_read_latest(tb_sim *s, const char *rundir, const tb_scene *sc,
                              char *path_out, size_t path_len, tb_error *err);

/* Reads a checkpoint from an in-memory file image (label names it in messages). s is zeroed first, so tb_sim_free(s) is safe whatever the result. */
int tb_checkpoint_read_image(tb_sim *s, const void *image, size_t size, const char *label, const tb_scene *sc, tb_error *err);

/* What this binary records as its build: version, compiler, flags. */
const char *tb_build_string(void);

#endif
