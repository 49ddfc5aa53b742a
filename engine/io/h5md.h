/* The H5MD 1.0 layout of the run output (docs/output.md), shared by the
 * segment files and the entry point run.h5:
 *
 *   /h5md                      version = [1, 0]; author (name); creator (name, version)
 *   /particles/all/box         dimension = 3, boundary = none x 3; edges = [D, D, L]
 *   /particles/all/species     int32 [N] (attribute species_names)
 *   /particles/all/diameter    float64 [N]
 *   /particles/all/id          int32 [N]
 *   /particles/all/position    step int64 [T], time float64 [T], value float32 [T, N, 3]
 *   /particles/all/velocity    the same, when frames record velocities
 *   /observables/axial_volume  value float64 [T, K, S]
 *   /observables/<scalar>      value float64 or int64 [T]
 *
 * A series is present only when it has samples. */
#ifndef TB_H5MD_H
#define TB_H5MD_H

#include <hdf5.h>

#include "h5util.h"
#include "sim.h"

#define TB_OUTPUT_FORMAT 1

/* The time series, in the order the segment writer writes them. */
enum {
    TB_SERIES_POSITION,
    TB_SERIES_VELOCITY,
    TB_SERIES_AXIAL_VOLUME,
    TB_SERIES_KINETIC,
    TB_SERIES_ROTATIONAL,
    TB_SERIES_POTENTIAL,
    TB_SERIES_ELASTIC,
    TB_SERIES_RESIDUAL,
    TB_SERIES_MAX_OVERLAP,
    TB_SERIES_PAIR_CONTACTS,
    TB_SERIES_WALL_CONTACTS,
    TB_NSERIES
};
/* the first and last of the per-revolution scalars */
#define TB_SERIES_SCALAR0 TB_SERIES_KINETIC
#define TB_SERIES_SCALAR1 TB_SERIES_WALL_CONTACTS

typedef struct tb_series_info {
    const char *group;   /* absolute path of the H5MD element group */
    int rank;            /* of value */
    int is_int;          /* value is int64 (else float64, or float32 for frames) */
    int is_frame;        /* value is float32 [T, N, 3] */
    const char *unit;    /* MD units */
    const char *about;   /* one line for the group's "description" attribute */
} tb_series_info;

extern const tb_series_info tb_series[TB_NSERIES];

/* The file and value types of series k (file little-endian, memory native). */
hid_t tb_series_ftype(int k);
hid_t tb_series_mtype(int k);

/* The filter of every chunked dataset of the run output: the scene's
 * [output] compression (TB_H5_ZSTD or TB_H5_DEFLATE). */
int tb_h5md_compression(const tb_sim *s);

/* /h5md: version [1, 0], author and creator. */
int tb_h5md_write_meta(tb_h5w *w, hid_t fid);

/* The box group of a particle group, with dimension = 3 and boundary =
 * none x 3 (its edges are the caller's); -1 on failure. */
hid_t tb_h5md_box(tb_h5w *w, hid_t all);

/* The time-independent datasets of a particle group: species (with
 * species_names), diameter, id. */
int tb_h5md_write_static(tb_h5w *w, hid_t all, const tb_sim *s);

/* Writes the root attributes, /h5md, /particles/all with its box and
 * time-independent datasets, and an empty /observables. */
int tb_h5md_write_header(tb_h5w *w, hid_t fid, const tb_sim *s);

/* The group of series k, with its intermediate groups (created by the
 * header); -1 on failure (recorded in w). */
hid_t tb_h5md_series_group(tb_h5w *w, hid_t fid, int k);

/* The axial_volume group's attributes: slice_width, nslices, species_names,
 * unit. */
int tb_h5md_axial_attrs(tb_h5w *w, hid_t g, const tb_sim *s, double slice_width, int64_t nslices);

#endif
