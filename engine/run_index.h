/* RUNDIR/output/run.h5, the run output's entry point (docs/output.md): the
 * H5MD layout of the segments, with every time series a virtual dataset
 * that concatenates the recorded segments along time, so that a reader
 * sees one continuous series. Derived data: rebuilt from the checkpoint's
 * segment list whenever it is missing or stale. */
#ifndef TB_RUN_INDEX_H
#define TB_RUN_INDEX_H

#include "sim.h"

/* Writes outdir/run.h5 for s->segments (temporary file, fsync, rename,
 * folder fsync), unless the existing one was built from the same list and
 * force is 0. Fault points "index-write" and "index-rename". */
int tb_run_index_write(const tb_sim *s, const char *outdir, int force, tb_error *err);

/* The hash of a segment list that run.h5 records (segments_hash), 32 hex. */
void tb_run_index_hash(const tb_sim *s, char hex[33]);

#endif
