#include "ckpt_output.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5util.h"
#include "h5zstd.h"
#include "segment.h"

#define TB_SEGMENTS_MAX 10000000     /* records a checkpoint may claim */
#define TB_SEGMENTS_CHUNK 65536
#define TB_DIAG_ZSTD_LEVEL 3

/* /diagnostics attributes, in writing order */
enum { D_WORK_WALL, D_WORK_GROWTH, D_DISSIPATED, D_MAX_OVERLAP, D_REF_ENERGY, D_REF_WORK_WALL,
       D_REF_WORK_GROWTH, D_REF_DISSIPATED, D_N };
static const char *const diag_names[D_N] = {
    "work_wall", "work_growth", "dissipated", "max_overlap", "reference_energy",
    "reference_work_wall", "reference_work_growth", "reference_dissipated"};

/* The file's compound type for one record (packed, little-endian) and the
 * memory one (tb_segment). */
static hid_t segment_type(int file)
{
    hid_t name = H5Tcopy(H5T_C_S1), sum = H5Tcopy(H5T_C_S1), t = -1;
    if (name < 0 || sum < 0 || H5Tset_size(name, sizeof ((tb_segment *)0)->name) < 0 ||
        H5Tset_strpad(name, H5T_STR_NULLTERM) < 0 ||
        H5Tset_size(sum, sizeof ((tb_segment *)0)->checksum) < 0 ||
        H5Tset_strpad(sum, H5T_STR_NULLTERM) < 0)
        goto done;
    size_t n = sizeof ((tb_segment *)0)->name, c = sizeof ((tb_segment *)0)->checksum;
    if (file) {
        t = H5Tcreate(H5T_COMPOUND, n + 8 + 8 + c);
        if (t < 0 || H5Tinsert(t, "name", 0, name) < 0 ||
            H5Tinsert(t, "first_step", n, H5T_STD_I64LE) < 0 ||
            H5Tinsert(t, "last_step", n + 8, H5T_STD_I64LE) < 0 ||
            H5Tinsert(t, "checksum", n + 16, sum) < 0) {
            if (t >= 0) H5Tclose(t);
            t = -1;
        }
    } else {
        t = H5Tcreate(H5T_COMPOUND, sizeof(tb_segment));
        if (t < 0 || H5Tinsert(t, "name", offsetof(tb_segment, name), name) < 0 ||
            H5Tinsert(t, "first_step", offsetof(tb_segment, first_step), H5T_NATIVE_INT64) < 0 ||
            H5Tinsert(t, "last_step", offsetof(tb_segment, last_step), H5T_NATIVE_INT64) < 0 ||
            H5Tinsert(t, "checksum", offsetof(tb_segment, checksum), sum) < 0) {
            if (t >= 0) H5Tclose(t);
            t = -1;
        }
    }
done:
    if (name >= 0) H5Tclose(name);
    if (sum >= 0) H5Tclose(sum);
    return t;
}

/* ------------------------------------------------------------------ write */

static int write_segments(tb_h5w *w, hid_t g, const tb_sim *s)
{
    if (w->rc) return w->rc;
    hsize_t m = (hsize_t)(s->nsegments > 0 ? s->nsegments : 0);
    /* an empty table too (a chunk of 1 row, extendible), like the
     * checkpoint's other empty tables */
    hsize_t maxdims = m ? m : H5S_UNLIMITED;
    hsize_t chunk = m ? (m < TB_SEGMENTS_CHUNK ? m : TB_SEGMENTS_CHUNK) : 1;
    const unsigned level = TB_DIAG_ZSTD_LEVEL;
    hid_t ft = segment_type(1), mt = segment_type(0);
    hid_t space = H5Screate_simple(1, &m, &maxdims), dcpl = H5Pcreate(H5P_DATASET_CREATE), d = -1;
    if (ft < 0 || mt < 0 || space < 0 || dcpl < 0 || H5Pset_obj_track_times(dcpl, 0) < 0 ||
        H5Pset_chunk(dcpl, 1, &chunk) < 0 || H5Pset_fletcher32(dcpl) < 0 ||
        H5Pset_shuffle(dcpl) < 0 ||
        H5Pset_filter(dcpl, TB_H5Z_FILTER_ZSTD, H5Z_FLAG_OPTIONAL, 1, &level) < 0 ||
        (d = H5Dcreate2(g, "segments", ft, space, H5P_DEFAULT, dcpl, H5P_DEFAULT)) < 0 ||
        (m > 0 && H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, s->segments) < 0))
        tb_h5w_fail(w, "/output/segments");
    if (d >= 0) H5Dclose(d);
    if (dcpl >= 0) H5Pclose(dcpl);
    if (space >= 0) H5Sclose(space);
    if (mt >= 0) H5Tclose(mt);
    if (ft >= 0) H5Tclose(ft);
    return w->rc;
}

int tb_ckpt_output_write(hid_t fid, const tb_sim *s, const char *path, tb_error *err)
{
    tb_h5w w = {path, "checkpoint", err, TB_OK, {NULL}};
    double v[D_N] = {s->work_wall, s->work_growth, s->dissipated, s->max_overlap,
                     s->sample_ref.energy, s->sample_ref.work_wall, s->sample_ref.work_growth,
                     s->sample_ref.dissipated};
    int64_t ref_step = s->sample_ref.valid ? s->sample_ref.step : -1;
    if (!s->sample_ref.valid)
        for (int k = D_REF_ENERGY; k < D_N; k++) v[k] = 0.0;
    hid_t g = tb_h5w_group(&w, fid, "diagnostics");
    for (int k = 0; k < D_N; k++) tb_h5w_attr_f64(&w, g, diag_names[k], v[k]);
    tb_h5w_attr_i64(&w, g, "reference_step", ref_step);
    if (g >= 0) H5Gclose(g);
    g = tb_h5w_group(&w, fid, "output");
    write_segments(&w, g, s);
    if (g >= 0) H5Gclose(g);
    return w.rc;
}

/* ------------------------------------------------------------------- read */

__attribute__((format(printf, 3, 4)))
static int refuse(char *why, size_t whylen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, whylen, fmt, ap);
    va_end(ap);
    return TB_EINVAL;
}

static int read_scalar_attr(hid_t g, const char *name, H5T_class_t cls, hid_t mtype, void *out)
{
    if (H5Aexists(g, name) <= 0) return -1;
    hid_t a = H5Aopen(g, name, H5P_DEFAULT);
    if (a < 0) return -1;
    hid_t sp = H5Aget_space(a), ty = H5Aget_type(a);
    int ok = sp >= 0 && ty >= 0 && H5Sget_simple_extent_npoints(sp) == 1 && H5Tget_class(ty) == cls &&
             H5Tget_size(ty) == 8 && H5Aread(a, mtype, out) >= 0;
    if (ty >= 0) H5Tclose(ty);
    if (sp >= 0) H5Sclose(sp);
    H5Aclose(a);
    return ok ? 0 : -1;
}

static int read_diagnostics(hid_t fid, tb_sim *s, char *why, size_t whylen)
{
    /* absent: a checkpoint from before the diagnostics were kept */
    htri_t ex = H5Lexists(fid, "/diagnostics", H5P_DEFAULT);
    if (ex == 0) return TB_OK;
    if (ex < 0) return refuse(why, whylen, "group /diagnostics cannot be looked up (damaged?)");
    hid_t g = H5Gopen2(fid, "/diagnostics", H5P_DEFAULT);
    if (g < 0) return refuse(why, whylen, "group /diagnostics does not open");
    double v[D_N];
    int64_t ref_step = -1;
    int rc = TB_OK;
    for (int k = 0; k < D_N && !rc; k++) {
        if (read_scalar_attr(g, diag_names[k], H5T_FLOAT, H5T_NATIVE_DOUBLE, &v[k]))
            rc = refuse(why, whylen, "/diagnostics: attribute %s missing or not a float64",
                        diag_names[k]);
        else if (!isfinite(v[k]))
            rc = refuse(why, whylen, "/diagnostics: %s is not finite", diag_names[k]);
    }
    if (!rc && read_scalar_attr(g, "reference_step", H5T_INTEGER, H5T_NATIVE_INT64, &ref_step))
        rc = refuse(why, whylen, "/diagnostics: attribute reference_step missing or not an int64");
    H5Gclose(g);
    if (rc) return rc;
    if (!(v[D_MAX_OVERLAP] >= 0.0))
        return refuse(why, whylen, "/diagnostics: max_overlap %g is negative", v[D_MAX_OVERLAP]);
    if (ref_step < -1 || ref_step > s->step)
        return refuse(why, whylen, "/diagnostics: reference_step %lld outside -1..%lld",
                      (long long)ref_step, (long long)s->step);
    s->work_wall = v[D_WORK_WALL];
    s->work_growth = v[D_WORK_GROWTH];
    s->dissipated = v[D_DISSIPATED];
    s->max_overlap = v[D_MAX_OVERLAP];
    s->sample_ref.valid = ref_step >= 0;
    s->sample_ref.step = ref_step >= 0 ? ref_step : 0;
    s->sample_ref.energy = v[D_REF_ENERGY];
    s->sample_ref.work_wall = v[D_REF_WORK_WALL];
    s->sample_ref.work_growth = v[D_REF_WORK_GROWTH];
    s->sample_ref.dissipated = v[D_REF_DISSIPATED];
    return TB_OK;
}

static int read_segments(hid_t fid, tb_sim *s, char *why, size_t whylen)
{
    /* absent: a checkpoint from before the run output; present, it holds
     * the table (a damaged group header fails the lookup) */
    htri_t ex = H5Lexists(fid, "/output", H5P_DEFAULT);
    if (ex == 0) return TB_OK;
    if (ex > 0) ex = H5Lexists(fid, "/output/segments", H5P_DEFAULT);
    if (ex <= 0) return refuse(why, whylen, "no readable dataset /output/segments (damaged?)");
    int rc = TB_OK;
    hid_t d = H5Dopen2(fid, "/output/segments", H5P_DEFAULT);
    hid_t sp = d >= 0 ? H5Dget_space(d) : -1, ty = d >= 0 ? H5Dget_type(d) : -1;
    hid_t ft = segment_type(1), mt = segment_type(0);
    hsize_t m = 0;
    tb_segment *seg = NULL;
    if (d < 0 || sp < 0 || ty < 0 || ft < 0 || mt < 0) {
        char h5[300];
        tb_h5_error(h5, sizeof h5);
        rc = refuse(why, whylen, "dataset /output/segments does not open: %s", h5);
        goto done;
    }
    if (H5Tequal(ty, ft) <= 0 || H5Sget_simple_extent_ndims(sp) != 1 ||
        H5Sget_simple_extent_dims(sp, &m, NULL) != 1) {
        rc = refuse(why, whylen, "dataset /output/segments has the wrong type or shape");
        goto done;
    }
    if (m > TB_SEGMENTS_MAX) {
        rc = refuse(why, whylen, "dataset /output/segments claims %llu records", (unsigned long long)m);
        goto done;
    }
    if (m > 0) {
        seg = calloc((size_t)m, sizeof *seg);
        if (!seg) { rc = refuse(why, whylen, "out of memory for %llu segment records", (unsigned long long)m); goto done; }
        if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, seg) < 0) {
            char h5[300];
            tb_h5_error(h5, sizeof h5);
            rc = refuse(why, whylen, "dataset /output/segments does not read back (corrupted?): %s", h5);
            goto done;
        }
    }
    char reason[400];
    if (tb_segments_validate(seg, (int64_t)m, s->step, reason, sizeof reason)) {
        rc = refuse(why, whylen, "/output/segments: %s", reason);
        goto done;
    }
    free(s->segments);
    s->segments = seg;
    s->nsegments = s->segcap = (int64_t)m;
    seg = NULL;
done:
    free(seg);
    if (mt >= 0) H5Tclose(mt);
    if (ft >= 0) H5Tclose(ft);
    if (ty >= 0) H5Tclose(ty);
    if (sp >= 0) H5Sclose(sp);
    if (d >= 0) H5Dclose(d);
    return rc;
}

int tb_ckpt_output_read(hid_t fid, tb_sim *s, char *why, size_t whylen)
{
    int rc = read_diagnostics(fid, s, why, whylen);
    if (!rc) rc = read_segments(fid, s, why, whylen);
    return rc;
}
