/* What a checkpoint records about the run output (docs/checkpoint.md,
 * "Diagnostics and output records"): the energy-balance accumulators and
 * the per-revolution series' reference (/diagnostics), and the list of
 * segment files (/output/segments). None of it is in the state hash: it
 * does not change the trajectory, but a resumed run needs it to record the
 * same samples. Called by checkpoint.c on an open file. */
#ifndef TB_CKPT_OUTPUT_H
#define TB_CKPT_OUTPUT_H

#include <hdf5.h>
#include <stddef.h>

#include "sim.h"

/* Writes /diagnostics and /output/segments of s into fid (the checkpoint
 * being written at path). */
int tb_ckpt_output_write(hid_t fid, const tb_sim *s, const char *path, tb_error *err);

/* Reads them into s, whose step is already set: absent groups (a checkpoint
 * from before they existed) leave zero accumulators, no reference and no
 * segments. A malformed record is TB_EINVAL with the reason in why. */
int tb_ckpt_output_read(hid_t fid, tb_sim *s, char *why, size_t whylen);

#endif
