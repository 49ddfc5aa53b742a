/* Small HDF5 helpers for the run output (segments, run.h5) and its records
 * in the checkpoint: files and objects created without timestamps in a
 * pinned format, so that the same contents give the same bytes; the HDF5
 * error stack silenced and turned into our messages.
 *
 * Writers carry a tb_h5w: the first failure is formatted at once (HDF5's
 * own reason is only on its stack until the next call) and every later
 * helper call is a no-op, so a writer is a straight list of calls with one
 * check at the end. */
#ifndef TB_H5UTIL_H
#define TB_H5UTIL_H

#include <hdf5.h>
#include <stddef.h>
#include <stdint.h>

#include "error.h"
#include "h5image.h"

typedef struct tb_h5_quiet {
    H5E_auto2_t func;
    void *data;
} tb_h5_quiet;

/* Silences HDF5's own printing; _end restores what the caller had. */
void tb_h5_quiet_begin(tb_h5_quiet *q);
void tb_h5_quiet_end(const tb_h5_quiet *q);

/* The innermost messages of the current HDF5 error stack, into buf. Call it
 * right after the failing call. */
const char *tb_h5_error(char *buf, size_t len);

/* A file being written: its path and what it is, for messages. */
typedef struct tb_h5w {
    const char *path;
    const char *what;   /* "segment", "run index", "checkpoint" */
    tb_error *err;
    int rc;             /* the first failure (TB_OK so far) */
    tb_h5image img;     /* the file is built in memory (h5image.h) */
} tb_h5w;

/* Records a failure "cannot write WHAT PATH: STAGE: hdf5 reason" (the first
 * one only) and returns w->rc. */
int tb_h5w_fail(tb_h5w *w, const char *stage);

/* An in-memory file for `path` in our pinned format (libver v110, no
 * times, attributes in object headers); written out by tb_h5image_write.
 * -1 on failure (the reason on HDF5's error stack). */
hid_t tb_h5_create_file(const char *path, tb_h5image *img);

/* Creates `path` (truncating) with libver bounds (v110, v110), no times, and
 * the root's attributes kept in its object header. -1 on failure (recorded). */
hid_t tb_h5w_create(tb_h5w *w, const char *path);
/* Flushes and closes fid (recorded on failure); *fid becomes -1. */
int tb_h5w_close(tb_h5w *w, hid_t *fid);

/* A group without times (attributes in the header); -1 on failure. */
hid_t tb_h5w_group(tb_h5w *w, hid_t loc, const char *name);

/* Attributes: `count` values (0: a scalar). */
int tb_h5w_attr(tb_h5w *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype, hsize_t count,
                const void *data);
int tb_h5w_attr_i64(tb_h5w *w, hid_t loc, const char *name, int64_t v);
int tb_h5w_attr_f64(tb_h5w *w, hid_t loc, const char *name, double v);
/* one fixed-length, NUL-terminated string */
int tb_h5w_attr_str(tb_h5w *w, hid_t loc, const char *name, const char *s);
/* one variable-length string (what h5py reads as str, not bytes) */
int tb_h5w_attr_vstr(tb_h5w *w, hid_t loc, const char *name, const char *s);
/* `count` fixed-length strings of `size` bytes each, back to back */
int tb_h5w_attr_strs(tb_h5w *w, hid_t loc, const char *name, const char *data, size_t size,
                     hsize_t count);

/* A chunked dataset of rank 1..3 with the filters Fletcher32, shuffle and
 * zstd (32015, level 3, optional), written whole from data. dims[k] >= 1. */
int tb_h5w_dataset(tb_h5w *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                   const hsize_t *dims, const hsize_t *chunk, const void *data);

/* The same with the compression of the run output's [output] choice:
 * TB_H5_ZSTD as above, or TB_H5_DEFLATE: Fletcher32, shuffle and deflate
 * (HDF5's built-in filter 1, level TB_H5_DEFLATE_LEVEL), which every HDF5
 * reads without a plugin. */
enum { TB_H5_ZSTD = 0, TB_H5_DEFLATE = 1 };
#define TB_H5_DEFLATE_LEVEL 6
int tb_h5w_dataset_c(tb_h5w *w, int compression, hid_t loc, const char *name, hid_t ftype,
                     hid_t mtype, int rank, const hsize_t *dims, const hsize_t *chunk,
                     const void *data);

/* Creates `path` for writing exclusively: a stale file or symlink of that
 * name is unlinked first (unlink never follows a symlink), then opened with
 * O_CREAT | O_EXCL | O_NOFOLLOW, mode 0644. The fd, or -1 with errno. */
int tb_create_exclusive(const char *path);

/* fsync of a file or a folder (flags O_RDONLY or O_RDONLY|O_DIRECTORY);
 * -1 with errno set on failure. */
int tb_fsync_path(const char *path, int flags);

#endif
