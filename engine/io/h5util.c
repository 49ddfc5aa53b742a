#include "h5util.h"

#include "h5image.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "h5zstd.h"

#define TB_H5_ZSTD_LEVEL 3

void tb_h5_quiet_begin(tb_h5_quiet *q)
{
    q->func = NULL;
    q->data = NULL;
    H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

void tb_h5_quiet_end(const tb_h5_quiet *q)
{
    H5Eset_auto2(H5E_DEFAULT, q->func, q->data);
}

typedef struct h5_msg {
    char *buf;
    size_t len;
    int count;
} h5_msg;

static herr_t h5_walk(unsigned n, const H5E_error2_t *e, void *data)
{
    (void)n;
    h5_msg *m = data;
    if (m->count >= 3 || !e->desc || !e->desc[0]) return 0;
    size_t used = strlen(m->buf);
    if (used + 1 < m->len)
        snprintf(m->buf + used, m->len - used, "%s%s", m->count ? "; " : "", e->desc);
    m->count++;
    return 0;
}

const char *tb_h5_error(char *buf, size_t len)
{
    buf[0] = '\0';
    h5_msg m = {buf, len, 0};
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk, &m);
    if (!buf[0]) snprintf(buf, len, "unknown HDF5 error");
    return buf;
}

int tb_h5w_fail(tb_h5w *w, const char *stage)
{
    if (w->rc) return w->rc;
    char h5[512];
    tb_h5_error(h5, sizeof h5);
    w->rc = tb_fail(w->err, TB_EIO, "cannot write %s %s: %s: %s", w->what, w->path, stage, h5);
    return w->rc;
}

hid_t tb_h5_create_file(const char *path, tb_h5image *img)
{
    /* v110 objects: every object header and chunk index has a checksum, and
     * the format stays the same under a newer HDF5; no times anywhere; more
     * than 8 attributes stay in the object header (under its checksum)
     * instead of moving to a fractal heap. Built in memory (h5image.h). */
    hid_t fapl = tb_h5image_fapl(), fcpl = H5Pcreate(H5P_FILE_CREATE), fid = -1;
    if (fapl >= 0 && fcpl >= 0 && H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110) >= 0 &&
        H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) >= 0 && H5Pset_obj_track_times(fcpl, 0) >= 0 &&
        H5Pset_attr_phase_change(fcpl, 64, 32) >= 0)
        fid = tb_h5image_create(path, fcpl, fapl, img);
    if (fcpl >= 0) H5Pclose(fcpl);
    if (fapl >= 0) H5Pclose(fapl);
    return fid;
}

hid_t tb_h5w_create(tb_h5w *w, const char *path)
{
    if (w->rc) return -1;
    hid_t fid = tb_h5_create_file(path, &w->img);
    if (fid < 0) tb_h5w_fail(w, "create");
    return fid;
}

int tb_h5w_close(tb_h5w *w, hid_t *fid)
{
    if (*fid < 0) return w->rc;
    if (w->rc) {
        tb_h5image_discard(*fid, &w->img);   /* in memory: nothing half-written on disk */
    } else {
        int rc = tb_h5image_write(*fid, &w->img, w->path, w->what, w->err);
        if (rc) w->rc = rc;
    }
    *fid = -1;
    return w->rc;
}

hid_t tb_h5w_group(tb_h5w *w, hid_t loc, const char *name)
{
    if (w->rc) return -1;
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE), g = -1;
    if (gcpl < 0 || H5Pset_obj_track_times(gcpl, 0) < 0 || H5Pset_attr_phase_change(gcpl, 64, 32) < 0 ||
        (g = H5Gcreate2(loc, name, H5P_DEFAULT, gcpl, H5P_DEFAULT)) < 0)
        tb_h5w_fail(w, name);
    if (gcpl >= 0) H5Pclose(gcpl);
    return g;
}

int tb_h5w_attr(tb_h5w *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype, hsize_t count,
                const void *data)
{
    if (w->rc) return w->rc;
    hid_t space = count == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, NULL);
    hid_t a = space >= 0 ? H5Acreate2(loc, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT) : -1;
    if (a < 0 || H5Awrite(a, mtype, data) < 0) tb_h5w_fail(w, name);
    if (a >= 0) H5Aclose(a);
    if (space >= 0) H5Sclose(space);
    return w->rc;
}

int tb_h5w_attr_i64(tb_h5w *w, hid_t loc, const char *name, int64_t v)
{
    return tb_h5w_attr(w, loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, 0, &v);
}

int tb_h5w_attr_f64(tb_h5w *w, hid_t loc, const char *name, double v)
{
    return tb_h5w_attr(w, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, &v);
}

int tb_h5w_attr_strs(tb_h5w *w, hid_t loc, const char *name, const char *data, size_t size,
                     hsize_t count)
{
    if (w->rc) return w->rc;
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0 || H5Tset_size(t, size) < 0 || H5Tset_strpad(t, H5T_STR_NULLTERM) < 0)
        tb_h5w_fail(w, name);
    else
        tb_h5w_attr(w, loc, name, t, t, count, data);
    if (t >= 0) H5Tclose(t);
    return w->rc;
}

int tb_h5w_attr_vstr(tb_h5w *w, hid_t loc, const char *name, const char *s)
{
    if (w->rc) return w->rc;
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0 || H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0)
        tb_h5w_fail(w, name);
    else
        tb_h5w_attr(w, loc, name, t, t, 0, &s);
    if (t >= 0) H5Tclose(t);
    return w->rc;
}

int tb_h5w_attr_str(tb_h5w *w, hid_t loc, const char *name, const char *s)
{
    return tb_h5w_attr_strs(w, loc, name, s, strlen(s) + 1, 0);
}

int tb_h5w_dataset(tb_h5w *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                   const hsize_t *dims, const hsize_t *chunk, const void *data)
{
    return tb_h5w_dataset_c(w, TB_H5_ZSTD, loc, name, ftype, mtype, rank, dims, chunk, data);
}

int tb_h5w_dataset_c(tb_h5w *w, int compression, hid_t loc, const char *name, hid_t ftype,
                     hid_t mtype, int rank, const hsize_t *dims, const hsize_t *chunk,
                     const void *data)
{
    if (w->rc) return w->rc;
    const unsigned level = TB_H5_ZSTD_LEVEL;
    hid_t space = H5Screate_simple(rank, dims, NULL), dcpl = -1, d = -1;
    if (space < 0) return tb_h5w_fail(w, name);
    dcpl = H5Pcreate(H5P_DATASET_CREATE);
    /* the pipeline in this order: Fletcher32, shuffle (it groups the bytes
     * of equal significance, which is what lets float data compress at
     * all), then the compressor */
    if (dcpl < 0 || H5Pset_obj_track_times(dcpl, 0) < 0 || H5Pset_chunk(dcpl, rank, chunk) < 0 ||
        H5Pset_fletcher32(dcpl) < 0 || H5Pset_shuffle(dcpl) < 0 ||
        (compression == TB_H5_DEFLATE
             ? H5Pset_deflate(dcpl, TB_H5_DEFLATE_LEVEL)
             : H5Pset_filter(dcpl, TB_H5Z_FILTER_ZSTD, H5Z_FLAG_OPTIONAL, 1, &level)) < 0 ||
        (d = H5Dcreate2(loc, name, ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT)) < 0 ||
        H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        tb_h5w_fail(w, name);
    if (d >= 0) H5Dclose(d);
    if (dcpl >= 0) H5Pclose(dcpl);
    H5Sclose(space);
    return w->rc;
}

int tb_create_exclusive(const char *path)
{
    if (unlink(path) != 0 && errno != ENOENT) return -1;
    return open(path, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
}

int tb_fsync_path(const char *path, int flags)
{
    int fd = open(path, flags);
    if (fd < 0) return -1;
    int rc = fsync(fd);
    int e = errno;
    close(fd);
    errno = e;
    return rc;
}
