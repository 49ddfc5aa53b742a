/* HDF5 files built in memory and written out by us. HDF5's core driver (no
 * backing store) holds the whole file; tb_h5image_write closes it, takes the
 * final bytes and puts them in place with plain write() and fsync(). So a
 * full disk or an I/O error is one clear errno, with no half-closed HDF5
 * file left inside the library (with the sec2 driver, an ENOSPC leaves the
 * file open for ever, leaks, and prints "infinite loop closing library"). */
#ifndef TB_H5IMAGE_H
#define TB_H5IMAGE_H

#include <hdf5.h>

#include "error.h"

typedef struct tb_h5image {
    void *cap;   /* the captured buffer (h5image.c) */
} tb_h5image;

/* A file access property list for an in-memory file (core driver, grown in
 * 1 MiB steps, never backed by a file); -1 on failure. Add format settings
 * to it, then create the file with tb_h5image_create. */
hid_t tb_h5image_fapl(void);
/* `name` is only for the caller's messages: the in-memory file gets a name
 * no on-disk file can have (tb_h5image_name), so nothing on disk, e.g. a
 * stale temporary file of the same name, ever leaks into it. */
hid_t tb_h5image_create(const char *name, hid_t fcpl, hid_t fapl, tb_h5image *img);

/* A fresh name for an in-memory file, one no file on disk can have. */
void tb_h5image_name(char *out, size_t len);

/* Closes fid and keeps its final image in img (tb_h5image_bytes); on
 * failure the image is released and err names path. */
int tb_h5image_close(hid_t fid, tb_h5image *img, const char *path, const char *what, tb_error *err);

/* The bytes of a closed image (NULL, size 0 if none). */
const void *tb_h5image_bytes(const tb_h5image *img, size_t *size);

/* Writes a closed image to `path`, created exclusively (a stale file or
 * symlink of that name is removed first, never followed), fsync'd. On
 * failure the partial file is removed. The image stays in img. */
int tb_h5image_store(const tb_h5image *img, const char *path, const char *what, tb_error *err);

/* tb_h5image_close, then tb_h5image_store to `path`. On failure the partial file is removed and err names path and the
 * OS reason. Either way the image is released. */
int tb_h5image_write(hid_t fid, tb_h5image *img, const char *path, const char *what, tb_error *err);

/* Closes fid (if >= 0) and drops the image without writing. */
void tb_h5image_discard(hid_t fid, tb_h5image *img);

#endif
