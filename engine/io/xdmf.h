/* RUNDIR/output/frames.xmf: an XDMF 2 sidecar that presents run.h5's frames
 * to ParaView ("XDMF Reader") and VisIt as a temporal collection of point
 * sets (docs/output.md, "ParaView and VisIt"). Derived data, written by
 * tb_run_index_write after run.h5, whose datasets it references. */
#ifndef TB_XDMF_H
#define TB_XDMF_H

#include "segment.h"
#include "sim.h"

/* Writes the sidecar of s->segments (in outdir, probed as pr; use is
 * scratch of s->nsegments bytes) to tmp, recording the segment list hash
 * hex in its second line. */
int tb_xdmf_write(const tb_sim *s, const char *outdir, const tb_segment_probe *pr, char *use,
                  const char *tmp, const char *hex, tb_error *err);

/* 1 when path exists and records the segment list hash hex. */
int tb_xdmf_current(const char *path, const char *hex);

#endif
