/* RUNDIR/output/run.h5, the run output's entry point (docs/output.md): the
 * H5MD layout of the segments, with every time series a virtual dataset
 * that concatenates the recorded segments along time, so that a reader
 * sees one continuous series. With it, two views of its frames for other
 * tools: frames.h5md (MDAnalysis, frames_view.h) and frames.xmf (ParaView,
 * VisIt; xdmf.h). Derived data: all three rebuilt from the checkpoint's
 * segment list whenever one is missing or stale. */
#ifndef TB_RUN_INDEX_H
#define TB_RUN_INDEX_H

#include "h5util.h"
#include "segment.h"
#include "sim.h"

/* Writes outdir/run.h5, frames.h5md and frames.xmf for s->segments (each a
 * temporary file, fsync, rename; then a folder fsync), those of them not
 * built from the same list (all of them when force). Fault points
 * "index-write", "index-rename", "index-dirsync" (run.h5). */
int tb_run_index_write(const tb_sim *s, const char *outdir, int force, tb_error *err);

/* The segments run.h5 maps for series k (use[i] = 1): those holding it with
 * the shape of the newest one's (and its slice width, for axial_volume).
 * Returns the series' total length; *ref the newest segment holding it (-1:
 * none), *skipped and *first_skipped those left out. Outputs may be NULL. */
int64_t tb_run_index_use(int k, const tb_sim *s, const tb_segment_probe *pr, char *use,
                         int64_t *ref, int64_t *skipped, int64_t *first_skipped);

/* A virtual dataset DNAME in g concatenating GROUP/DNAME of the segments in
 * use along axis 0 (rank 1..3, tail = the dims after the first; total the
 * sum of their lengths). Unmapped elements read as -1 or NaN. */
int tb_run_index_vds(tb_h5w *w, hid_t g, const char *group, const char *dname, hid_t ftype,
                     int is_int, int rank, const int64_t *tail, int64_t total, const tb_sim *s,
                     const tb_segment_probe *pr, const char *use, int k);

/* The hash of a segment list that run.h5 records (segments_hash), 32 hex. */
void tb_run_index_hash(const tb_sim *s, char hex[33]);

#endif
