/* Run output (docs/output.md): what analysis needs, recorded while the run
 * advances. Samples are taken after the end step of a revolution (and on
 * the [output] *_steps schedules), kept in memory, and written as one
 * segment file per checkpoint interval just before the checkpoint that
 * records it; then RUNDIR/output/run.h5, the entry point over all segments,
 * is rewritten. Order: segment -> checkpoint -> run.h5, each written to a
 * temporary name and renamed, so that a kill at any point leaves every file
 * complete or absent and the next advance redoes exactly what was lost.
 *
 *   tb_output *out;
 *   tb_output_open(&out, &s, rundir, rebuild, &err);   continuity check
 *   opts.sample = tb_output_sample; opts.sample_ctx = out;
 *   tb_output_checkpoint(out, &s, ck, sizeof ck, &err); instead of tb_checkpoint_write
 *   tb_output_free(out);
 */
#ifndef TB_OUTPUT_H
#define TB_OUTPUT_H

#include <stddef.h>

#include "sim.h"

typedef struct tb_output tb_output;

/* Starts the output of an advance of s (its newest checkpoint read and
 * tb_verlet_prepare done): creates RUNDIR/output, removes temporary files
 * and segment files that end after the checkpoint's step (left by an
 * invocation killed before its checkpoint: they are recorded again), and
 * checks continuity: every segment the checkpoint records must exist with
 * its recorded content checksum, or the call fails (TB_EINVAL) naming the
 * segment and whether it is missing or changed. With rebuild, the records
 * are re-derived from the valid segment files present instead, every gap
 * is reported on stderr, and the checkpoint is rewritten at its step with
 * the new records. Then run.h5 is rebuilt if missing or stale. On success
 * *out is the recorder (tb_output_free it); on failure *out is NULL. */
int tb_output_open(tb_output **out, tb_sim *s, const char *rundir, int rebuild, tb_error *err);

/* Takes the samples due at s->step (a tb_advance_opts.sample callback; ctx
 * is the tb_output). Cheap when none is due. */
int tb_output_sample(tb_sim *s, void *ctx, tb_error *err);

/* Writes the segment of the samples taken since the last checkpoint (if
 * any; fault points "segment-write", "segment-rename", "segment-dirsync"),
 * records it in s->segments, writes the checkpoint of s (its path into ck),
 * then run.h5. */
int tb_output_checkpoint(tb_output *o, tb_sim *s, char *ck, size_t cklen, tb_error *err);

/* Samples taken since the last checkpoint (all series together). */
int64_t tb_output_pending(const tb_output *o);

void tb_output_free(tb_output *o);

#endif
