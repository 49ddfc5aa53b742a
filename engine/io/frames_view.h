/* RUNDIR/output/frames.h5md: run.h5's frames laid out the way MDAnalysis
 * 2.4's H5MD reader opens them with `MDAnalysis.Universe(path)` and no other
 * argument (docs/output.md, "MDAnalysis"). Derived data, written by
 * tb_run_index_write next to run.h5, over the same segments. */
#ifndef TB_FRAMES_VIEW_H
#define TB_FRAMES_VIEW_H

#include "segment.h"
#include "sim.h"

/* Writes the view of s->segments (probed as pr; use is scratch of
 * s->nsegments bytes) to tmp, recording the segment list hash hex. */
int tb_frames_view_write(const tb_sim *s, const tb_segment_probe *pr, char *use, const char *tmp,
                         const char *hex, tb_error *err);

#endif
