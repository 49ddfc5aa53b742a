/* HDF5 files built in memory and written out by us. HDF5's core driver (no
 * backing store) holds the whole file; tb_h5image_write puts its bytes in
 * place with plain write() and fsync(). So a full disk or an I/O error is
 * one clear errno, with no half-closed HDF5 file left inside the library
 * (with the sec2 driver, an ENOSPC leaves the file open for ever, leaks,
 * and prints "infinite loop closing library" at exit). */
#ifndef TB_H5IMAGE_H
#define TB_H5IMAGE_H

#include <hdf5.h>

#include "error.h"

/* A file access property list for an in-memory file (core driver, grown in
 * 1 MiB steps, never backed by a file); -1 on failure. */
hid_t tb_h5image_fapl(void);

/* Writes the image of the open in-memory file fid to `path` (created or
 * truncated, mode 0644), fsyncs it, and closes fid in every case. On failure
 * the partial file is removed and err names path and the OS reason. */
int tb_h5image_write(hid_t fid, const char *path, const char *what, tb_error *err);

#endif
