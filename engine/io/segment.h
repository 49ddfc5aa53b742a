/* Segment files of the run output (docs/output.md): their names, the list of
 * them a checkpoint records (s->segments), and the content checksum that
 * the continuity check compares. The layout inside a segment is h5md.h's. */
#ifndef TB_SEGMENT_H
#define TB_SEGMENT_H

#include <stddef.h>
#include <stdint.h>

#include "h5md.h"
#include "sim.h"

/* "seg-<first_step>-<last_step>.h5", both %012lld: 32 characters. Steps of
 * 10^12 or more do not fit the name and are refused. */
#define TB_SEGMENT_NAME_LEN 32
#define TB_SEGMENT_STEP_MAX 999999999999LL

/* Formats the name of the segment covering steps first..last; 0 when a step
 * is out of range (negative or above TB_SEGMENT_STEP_MAX). */
int tb_segment_name(char out[64], int64_t first, int64_t last);

/* Parses a name of exactly the form ^seg-[0-9]{12}-[0-9]{12}\.h5$; 1 and
 * the two steps when it is one. */
int tb_segment_parse_name(const char *name, int64_t *first, int64_t *last);

/* Checks a recorded list against the checkpoint at `step`: each name of the
 * form above and agreeing with its steps, 1 <= first <= last <= step, the
 * ranges increasing and disjoint, the checksum 32 lowercase hex digits. 0 or
 * TB_EINVAL with the record and the reason in why. */
int tb_segments_validate(const tb_segment *seg, int64_t n, int64_t step, char *why, size_t whylen);

/* Appends a record to s->segments (growing it). */
int tb_segment_append(tb_sim *s, const tb_segment *rec, tb_error *err);

/* What a segment file holds, as far as run.h5 needs to know. */
typedef struct tb_series_shape {
    int present;
    int64_t t;          /* samples */
    int rank;           /* of value, 1..3 */
    int64_t dims[3];    /* of value; dims[0] == t */
} tb_series_shape;

typedef struct tb_segment_probe {
    tb_series_shape series[TB_NSERIES];
    double slice_width; /* the axial_volume group's attribute (0 if absent) */
} tb_segment_probe;

/* Opens the segment file at path and computes its content checksum (below);
 * with probe != NULL also checks that it is a well-formed segment for steps
 * first..last (root attributes, every series' step, time and value of one
 * length, steps strictly increasing inside first..last, the value types
 * h5md.h gives) and describes it. The checksum (docs/output.md, "Segment
 * checksum", v2) is XXH3-128 (32 lowercase hex) over every group and
 * dataset in name order (H5Ovisit): for a dataset its path, element class
 * and size, rank, dims and data as little-endian bytes; for every object
 * its attributes in name order (name, type, dataspace, values). Virtual or
 * external datasets, and attributes other than integer, float or string,
 * are refused. hex == NULL: no checksum (only the probe). 0, or TB_EINVAL
 * with the reason in why. */
int tb_segment_inspect(const char *path, int64_t first, int64_t last, char hex[33],
                       tb_segment_probe *probe, char *why, size_t whylen);

/* The continuity check of one recorded segment: hex = its checksum as
 * above, *match = 2 if it equals `recorded`; 1 if `recorded` is instead
 * its v1 checksum (datasets only: what segments written before attributes
 * were covered carry in their records), in which case the probe's checks
 * must pass too; 0 if neither (the segment changed). probe as for
 * tb_segment_inspect, or NULL. 0, or TB_EINVAL (unreadable, or a v1 match
 * whose attributes fail the probe) with the reason in why. */
int tb_segment_verify(const char *path, int64_t first, int64_t last, const char *recorded,
                      char hex[33], int *match, tb_segment_probe *probe, char *why, size_t whylen);

#endif
