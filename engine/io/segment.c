#include "segment.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define XXH_STATIC_LINKING_ONLY  /* XXH3_state_t on the stack */
#include <xxhash.h>

#include "h5util.h"
#include "h5zstd.h"

_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
               "the segment checksum is defined over little-endian bytes");

/* the largest dataset and row the checksum reads, and how much of it at a
 * time (at least one row) */
#define TB_SEG_MAX_BYTES (((uint64_t)1) << 36)
#define TB_SEG_MAX_ROW (((uint64_t)1) << 30)
#define TB_SEG_BLOCK_BYTES (((uint64_t)1) << 24)

int tb_segment_name(char out[64], int64_t first, int64_t last)
{
    if (first < 0 || last < 0 || first > TB_SEGMENT_STEP_MAX || last > TB_SEGMENT_STEP_MAX) return 0;
    snprintf(out, 64, "seg-%012lld-%012lld.h5", (long long)first, (long long)last);
    return 1;
}

static int digits12(const char *p, int64_t *v)
{
    int64_t x = 0;
    for (int k = 0; k < 12; k++) {
        if (p[k] < '0' || p[k] > '9') return 0;
        x = x * 10 + (p[k] - '0');
    }
    *v = x;
    return 1;
}

int tb_segment_parse_name(const char *name, int64_t *first, int64_t *last)
{
    /* seg- DDDDDDDDDDDD - DDDDDDDDDDDD .h5 */
    if (strlen(name) != TB_SEGMENT_NAME_LEN || strncmp(name, "seg-", 4) != 0 || name[16] != '-' ||
        strcmp(name + 29, ".h5") != 0)
        return 0;
    int64_t a, b;
    if (!digits12(name + 4, &a) || !digits12(name + 17, &b)) return 0;
    *first = a;
    *last = b;
    return 1;
}

__attribute__((format(printf, 3, 4)))
static int why_fail(char *why, size_t whylen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, whylen, fmt, ap);
    va_end(ap);
    return TB_EINVAL;
}

int tb_segments_validate(const tb_segment *seg, int64_t n, int64_t step, char *why, size_t whylen)
{
    int64_t prev_last = 0;
    for (int64_t k = 0; k < n; k++) {
        const tb_segment *g = &seg[k];
        if (!memchr(g->name, '\0', sizeof g->name))
            return why_fail(why, whylen, "segment record %lld: name not terminated", (long long)k);
        int64_t a, b;
        if (!tb_segment_parse_name(g->name, &a, &b))
            return why_fail(why, whylen, "segment record %lld: name \"%.64s\" is not of the form "
                            "seg-<12 digits>-<12 digits>.h5", (long long)k, g->name);
        if (a != g->first_step || b != g->last_step)
            return why_fail(why, whylen, "segment record %lld (%s): steps %lld..%lld disagree with "
                            "its name", (long long)k, g->name, (long long)g->first_step,
                            (long long)g->last_step);
        if (!(1 <= a && a <= b && b <= step))
            return why_fail(why, whylen, "segment record %lld (%s): steps %lld..%lld are not "
                            "within 1..%lld (the checkpoint's step)", (long long)k, g->name,
                            (long long)a, (long long)b, (long long)step);
        if (k > 0 && a <= prev_last)
            return why_fail(why, whylen, "segment record %lld (%s) starts at step %lld, not after "
                            "the previous one's end %lld", (long long)k, g->name, (long long)a,
                            (long long)prev_last);
        if (!memchr(g->checksum, '\0', sizeof g->checksum) || strlen(g->checksum) != 32 ||
            strspn(g->checksum, "0123456789abcdef") != 32)
            return why_fail(why, whylen, "segment record %lld (%s): checksum is not 32 lowercase "
                            "hex digits", (long long)k, g->name);
        prev_last = b;
    }
    return TB_OK;
}

int tb_segment_append(tb_sim *s, const tb_segment *rec, tb_error *err)
{
    if (s->nsegments == s->segcap) {
        int64_t cap = s->segcap ? 2 * s->segcap : 16;
        tb_segment *v = realloc(s->segments, (size_t)cap * sizeof *v);
        if (!v) return tb_fail(err, TB_ENOMEM, "out of memory for %lld segment records", (long long)cap);
        s->segments = v;
        s->segcap = cap;
    }
    s->segments[s->nsegments++] = *rec;
    return TB_OK;
}

/* ---------------------------------------------------------------- inspect */

/* Two checksums in one pass (docs/output.md, "Segment checksum"): v2, the
 * current one, over every object's attributes and every dataset; v1, the
 * one segments written before attributes were covered carry in their
 * records, over the datasets only. The dataset part is the same bytes in
 * both. */
typedef struct visit {
    XXH3_state_t *h1, *h2;  /* h1 NULL: v2 only */
    char *why;
    size_t whylen;
    int rc;
    const char *path;
    const char *obj;        /* the object whose attributes are hashed */
} visit;

static void both(visit *v, const void *p, size_t n)
{
    if (v->h1) XXH3_128bits_update(v->h1, p, n);
    XXH3_128bits_update(v->h2, p, n);
}

static void v2only(visit *v, const void *p, size_t n)
{
    XXH3_128bits_update(v->h2, p, n);
}

static void v2_u64(visit *v, uint64_t x)
{
    v2only(v, &x, sizeof x);
}

static int visit_fail(visit *v, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int visit_fail(visit *v, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->why, v->whylen, fmt, ap);
    va_end(ap);
    v->rc = TB_EINVAL;
    return -1;   /* stops the iteration */
}

static int visit_h5fail(visit *v, const char *name, const char *what)
{
    char h5[400];
    tb_h5_error(h5, sizeof h5);
    return visit_fail(v, "dataset %s %s: %s", name, what, h5);
}

/* One dataset into the hash: path, class, size, rank, dims, then its data
 * read in blocks of rows as little-endian native values. */
static int hash_dataset(visit *v, hid_t d, const char *name)
{
    hid_t ty = H5Dget_type(d), sp = H5Dget_space(d), dcpl = H5Dget_create_plist(d);
    hid_t mtype = -1, fsel = -1, msp = -1;
    void *buf = NULL;
    int rc = 0;
    if (ty < 0 || sp < 0 || dcpl < 0) { rc = visit_h5fail(v, name, "does not open"); goto done; }
    if (H5Pget_layout(dcpl) == H5D_VIRTUAL || H5Pget_external_count(dcpl) != 0) {
        rc = visit_fail(v, "dataset %s refers to other files (virtual or external storage)", name);
        goto done;
    }
    H5T_class_t cls = H5Tget_class(ty);
    size_t size = H5Tget_size(ty);
    if (cls == H5T_INTEGER && H5Tget_sign(ty) == H5T_SGN_2 && (size == 4 || size == 8))
        mtype = size == 4 ? H5T_NATIVE_INT32 : H5T_NATIVE_INT64;
    else if (cls == H5T_FLOAT && (size == 4 || size == 8))
        mtype = size == 4 ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE;
    else {
        rc = visit_fail(v, "dataset %s has an element type other than int32, int64, float32, float64",
                        name);
        goto done;
    }
    int rank = H5Sget_simple_extent_ndims(sp);
    hsize_t dims[H5S_MAX_RANK];
    if (rank < 1 || rank > 3 || H5Sget_simple_extent_dims(sp, dims, NULL) != rank) {
        rc = visit_fail(v, "dataset %s has rank %d (1 to 3 expected)", name, rank);
        goto done;
    }
    /* bounded before anything is allocated */
    uint64_t row = size;
    int big = dims[0] > TB_SEG_MAX_BYTES;
    for (int k = 1; k < rank && !big; k++) {
        big = dims[k] > TB_SEG_MAX_ROW;
        if (!big) row *= dims[k];
        big = big || row > TB_SEG_MAX_ROW;
    }
    uint64_t total = big ? 0 : row * dims[0];
    if (big || total > TB_SEG_MAX_BYTES) {
        rc = visit_fail(v, "dataset %s is implausibly large", name);
        goto done;
    }

    both(v, name, strlen(name) + 1);
    unsigned char head[3] = {cls == H5T_FLOAT ? 'f' : 'i', (unsigned char)size, (unsigned char)rank};
    both(v, head, sizeof head);
    for (int k = 0; k < rank; k++) {
        int64_t dk = (int64_t)dims[k];
        both(v, &dk, sizeof dk);
    }
    if (total == 0) goto done;
    hsize_t rows_per = row ? (hsize_t)(TB_SEG_BLOCK_BYTES / row) : dims[0];
    if (rows_per < 1) rows_per = 1;
    if (rows_per > dims[0]) rows_per = dims[0];
    buf = malloc((size_t)(rows_per * row));
    if (!buf) { rc = visit_fail(v, "dataset %s: out of memory", name); goto done; }
    for (hsize_t r0 = 0; r0 < dims[0]; r0 += rows_per) {
        hsize_t start[3] = {r0, 0, 0}, count[3] = {dims[0] - r0 < rows_per ? dims[0] - r0 : rows_per,
                                                   rank > 1 ? dims[1] : 1, rank > 2 ? dims[2] : 1};
        fsel = H5Scopy(sp);
        msp = H5Screate_simple(rank, count, NULL);
        if (fsel < 0 || msp < 0 ||
            H5Sselect_hyperslab(fsel, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
            H5Dread(d, mtype, msp, fsel, H5P_DEFAULT, buf) < 0) {
            rc = visit_h5fail(v, name, "does not read back (damaged?)");
            goto done;
        }
        both(v, buf, (size_t)(count[0] * row));
        H5Sclose(fsel);
        H5Sclose(msp);
        fsel = msp = -1;
    }
done:
    free(buf);
    if (fsel >= 0) H5Sclose(fsel);
    if (msp >= 0) H5Sclose(msp);
    if (dcpl >= 0) H5Pclose(dcpl);
    if (sp >= 0) H5Sclose(sp);
    if (ty >= 0) H5Tclose(ty);
    return rc;
}

/* The native type an integer or float attribute is read as (its values
 * then hashed as little-endian bytes), or -1. */
static hid_t attr_native(H5T_class_t cls, size_t size, H5T_sign_t sign)
{
    if (cls == H5T_FLOAT) return size == 4 ? H5T_NATIVE_FLOAT : size == 8 ? H5T_NATIVE_DOUBLE : -1;
    if (cls != H5T_INTEGER || sign < 0) return -1;
    int u = sign == H5T_SGN_NONE;
    switch (size) {
    case 1: return u ? H5T_NATIVE_UINT8 : H5T_NATIVE_INT8;
    case 2: return u ? H5T_NATIVE_UINT16 : H5T_NATIVE_INT16;
    case 4: return u ? H5T_NATIVE_UINT32 : H5T_NATIVE_INT32;
    case 8: return u ? H5T_NATIVE_UINT64 : H5T_NATIVE_INT64;
    default: return -1;
    }
}

/* One attribute into the v2 hash: name and NUL; its type (i/u/f and size,
 * s: fixed string with size, padding and character set, v: variable string
 * with character set); its dataspace (scalar, null, or rank and dims); its
 * values (numbers little-endian, fixed strings as stored, variable strings
 * each as int64 length then bytes, -1 for a null one). Other types, and
 * more than TB_SEG_MAX_ATTR bytes, are refused. */
#define TB_SEG_MAX_ATTR (((uint64_t)1) << 24)
static herr_t hash_attr(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)info;
    visit *v = data;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    hid_t ty = a >= 0 ? H5Aget_type(a) : -1, sp = a >= 0 ? H5Aget_space(a) : -1, mt = -1;
    void *buf = NULL;
    int rc = 0;
    if (a < 0 || ty < 0 || sp < 0) {
        char h5[400];
        tb_h5_error(h5, sizeof h5);
        rc = visit_fail(v, "attribute %s of %s does not open: %s", name, v->obj, h5);
        goto done;
    }
    H5T_class_t cls = H5Tget_class(ty);
    size_t size = H5Tget_size(ty);
    int vstr = cls == H5T_STRING && H5Tis_variable_str(ty) > 0;
    unsigned char tdesc[4] = {0};
    if (cls == H5T_STRING) {
        tdesc[0] = vstr ? 'v' : 's';
        tdesc[1] = (unsigned char)H5Tget_strpad(ty);
        tdesc[2] = (unsigned char)H5Tget_cset(ty);
        if (vstr) {
            mt = H5Tcopy(H5T_C_S1);
            if (mt < 0 || H5Tset_size(mt, H5T_VARIABLE) < 0 || H5Tset_cset(mt, H5Tget_cset(ty)) < 0) {
                rc = visit_fail(v, "attribute %s of %s: cannot read its strings", name, v->obj);
                goto done;
            }
            tdesc[1] = 0;   /* the padding of a variable string is not its value */
        } else {
            mt = H5Tcopy(ty);
        }
    } else {
        hid_t nt = attr_native(cls, size, cls == H5T_INTEGER ? H5Tget_sign(ty) : H5T_SGN_NONE);
        if (nt < 0) {
            rc = visit_fail(v, "attribute %s of %s has a type other than integer, float or string "
                            "(of 1 to 8 bytes)", name, v->obj);
            goto done;
        }
        tdesc[0] = cls == H5T_FLOAT ? 'f' : H5Tget_sign(ty) == H5T_SGN_NONE ? 'u' : 'i';
        mt = H5Tcopy(nt);
    }
    if (mt < 0) { rc = visit_fail(v, "attribute %s of %s: out of memory", name, v->obj); goto done; }
    v2only(v, name, strlen(name) + 1);
    v2only(v, tdesc, sizeof tdesc);
    v2_u64(v, size);

    H5S_class_t sc = H5Sget_simple_extent_type(sp);
    hssize_t np = H5Sget_simple_extent_npoints(sp);
    int rank = H5Sget_simple_extent_ndims(sp);
    hsize_t dims[H5S_MAX_RANK];
    if (np < 0 || rank < 0 || rank > H5S_MAX_RANK || H5Sget_simple_extent_dims(sp, dims, NULL) != rank ||
        (sc != H5S_SCALAR && sc != H5S_SIMPLE && sc != H5S_NULL)) {
        rc = visit_fail(v, "attribute %s of %s has an unreadable dataspace", name, v->obj);
        goto done;
    }
    unsigned char sdesc = sc == H5S_SCALAR ? 'S' : sc == H5S_NULL ? 'N' : 'A';
    v2only(v, &sdesc, 1);
    if (sc == H5S_SIMPLE) {
        v2_u64(v, (uint64_t)rank);
        for (int k = 0; k < rank; k++) v2_u64(v, dims[k]);
    }
    if (sc == H5S_NULL || np == 0) goto done;
    size_t esize = vstr ? sizeof(char *) : size;
    if ((uint64_t)np > TB_SEG_MAX_ATTR / esize) {
        rc = visit_fail(v, "attribute %s of %s is implausibly large", name, v->obj);
        goto done;
    }
    buf = calloc((size_t)np, esize);
    if (!buf) { rc = visit_fail(v, "attribute %s of %s: out of memory", name, v->obj); goto done; }
    if (H5Aread(a, mt, buf) < 0) {
        char h5[400];
        tb_h5_error(h5, sizeof h5);
        rc = visit_fail(v, "attribute %s of %s does not read: %s", name, v->obj, h5);
        free(buf);
        buf = NULL;
        goto done;
    }
    if (vstr) {
        char **str = buf;
        uint64_t total = 0;
        for (hssize_t k = 0; k < np; k++) {
            uint64_t n = str[k] ? strlen(str[k]) : UINT64_MAX;
            v2_u64(v, n);
            if (str[k]) v2only(v, str[k], (size_t)n);
            total += str[k] ? n : 0;
        }
        H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, buf);
        if (total > TB_SEG_MAX_ATTR)
            rc = visit_fail(v, "attribute %s of %s is implausibly large", name, v->obj);
    } else {
        v2only(v, buf, (size_t)np * size);
    }
done:
    free(buf);
    if (mt >= 0) H5Tclose(mt);
    if (sp >= 0) H5Sclose(sp);
    if (ty >= 0) H5Tclose(ty);
    if (a >= 0) H5Aclose(a);
    return rc;
}

/* An object's attributes into the v2 hash: their count, then each in name
 * order. */
static int hash_attrs(visit *v, hid_t obj, const char *name)
{
    H5O_info_t oi;
    if (H5Oget_info2(obj, &oi, H5O_INFO_NUM_ATTRS) < 0) {
        char h5[400];
        tb_h5_error(h5, sizeof h5);
        return visit_fail(v, "object %s: its attributes cannot be listed: %s", name, h5);
    }
    v2_u64(v, (uint64_t)oi.num_attrs);
    v->obj = name;
    hsize_t idx = 0;
    herr_t e = H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, hash_attr, v);
    if (v->rc) return -1;
    if (e < 0 || idx != oi.num_attrs) {
        char h5[400];
        tb_h5_error(h5, sizeof h5);
        return visit_fail(v, "object %s: its attributes cannot be listed: %s", name, h5);
    }
    return 0;
}

static herr_t visit_object(hid_t obj, const char *name, const H5O_info_t *info, void *data)
{
    visit *v = data;
    if (info->type != H5O_TYPE_GROUP && info->type != H5O_TYPE_DATASET)
        return visit_fail(v, "object %s is not a group or dataset", name);
    hid_t o = H5Oopen(obj, name, H5P_DEFAULT);
    if (o < 0) return visit_h5fail(v, name, "does not open");
    int rc = 0;
    if (info->type == H5O_TYPE_GROUP) {
        v2only(v, "g", 1);
        v2only(v, name, strlen(name) + 1);
    } else {
        v2only(v, "d", 1);
        rc = hash_dataset(v, o, name);
    }
    if (!rc) rc = hash_attrs(v, o, name);
    H5Oclose(o);
    return rc;
}

/* Reads an int64 root attribute. */
static int read_i64_attr(hid_t fid, const char *name, int64_t *out)
{
    if (H5Aexists(fid, name) <= 0) return -1;
    hid_t a = H5Aopen(fid, name, H5P_DEFAULT);
    if (a < 0) return -1;
    hid_t sp = H5Aget_space(a), ty = H5Aget_type(a);
    int ok = sp >= 0 && ty >= 0 && H5Sget_simple_extent_npoints(sp) == 1 &&
             H5Tget_class(ty) == H5T_INTEGER && H5Aread(a, H5T_NATIVE_INT64, out) >= 0;
    if (ty >= 0) H5Tclose(ty);
    if (sp >= 0) H5Sclose(sp);
    H5Aclose(a);
    return ok ? 0 : -1;
}

/* The shape of one dataset: 0 and its rank/dims, or -1. */
static int dataset_shape(hid_t fid, const char *path, H5T_class_t cls, size_t size, int *rank,
                         hsize_t dims[3])
{
    if (H5Lexists(fid, path, H5P_DEFAULT) <= 0) return -1;
    hid_t d = H5Dopen2(fid, path, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t sp = H5Dget_space(d), ty = H5Dget_type(d);
    int r = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    int ok = ty >= 0 && H5Tget_class(ty) == cls && H5Tget_size(ty) == size && r >= 1 && r <= 3 &&
             H5Sget_simple_extent_dims(sp, dims, NULL) == r;
    if (ty >= 0) H5Tclose(ty);
    if (sp >= 0) H5Sclose(sp);
    H5Dclose(d);
    *rank = r;
    return ok ? 0 : -1;
}

/* The series of a segment: shapes consistent, steps strictly increasing in
 * first..last. */
static int probe_segment(hid_t fid, int64_t first, int64_t last, tb_segment_probe *pr, char *why,
                         size_t whylen)
{
    memset(pr, 0, sizeof *pr);
    int64_t a, b;
    if (read_i64_attr(fid, "first_step", &a) || read_i64_attr(fid, "last_step", &b))
        return why_fail(why, whylen, "no first_step / last_step attributes");
    if (a != first || b != last)
        return why_fail(why, whylen, "its attributes say steps %lld..%lld, its name %lld..%lld",
                        (long long)a, (long long)b, (long long)first, (long long)last);
    int any = 0;
    for (int k = 0; k < TB_NSERIES; k++) {
        const tb_series_info *si = &tb_series[k];
        char path[128];
        snprintf(path, sizeof path, "%s/step", si->group);
        htri_t ex = H5Lexists(fid, si->group, H5P_DEFAULT);
        if (ex <= 0) continue;
        int rs, rt, rv;
        hsize_t ds[3], dt[3], dv[3];
        int bad = dataset_shape(fid, path, H5T_INTEGER, 8, &rs, ds);
        snprintf(path, sizeof path, "%s/time", si->group);
        bad = bad || dataset_shape(fid, path, H5T_FLOAT, 8, &rt, dt);
        snprintf(path, sizeof path, "%s/value", si->group);
        bad = bad || dataset_shape(fid, path, si->is_int ? H5T_INTEGER : H5T_FLOAT,
                                   si->is_frame ? 4 : 8, &rv, dv);
        if (bad || rs != 1 || rt != 1 || rv != si->rank || ds[0] != dt[0] || dv[0] != ds[0] ||
            ds[0] < 1 || ds[0] > (hsize_t)(last - first + 1))
            return why_fail(why, whylen, "series %s is malformed (step, time and value of one "
                            "length and the documented types expected)", si->group);
        int64_t *steps = malloc((size_t)ds[0] * sizeof *steps);
        if (!steps) return why_fail(why, whylen, "out of memory");
        snprintf(path, sizeof path, "%s/step", si->group);
        hid_t d = H5Dopen2(fid, path, H5P_DEFAULT);
        int ok = d >= 0 && H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, steps) >= 0;
        if (d >= 0) H5Dclose(d);
        for (hsize_t q = 0; ok && q < ds[0]; q++)
            ok = steps[q] >= first && steps[q] <= last && (q == 0 || steps[q] > steps[q - 1]);
        free(steps);
        if (!ok)
            return why_fail(why, whylen, "series %s: steps unreadable, not increasing or outside "
                            "%lld..%lld", si->group, (long long)first, (long long)last);
        tb_series_shape *sh = &pr->series[k];
        sh->present = 1;
        sh->t = (int64_t)ds[0];
        sh->rank = rv;
        for (int q = 0; q < rv; q++) sh->dims[q] = (int64_t)dv[q];
        any = 1;
    }
    if (!any) return why_fail(why, whylen, "it holds no samples");
    if (pr->series[TB_SERIES_AXIAL_VOLUME].present) {
        hid_t g = H5Gopen2(fid, tb_series[TB_SERIES_AXIAL_VOLUME].group, H5P_DEFAULT);
        double w = 0.0;
        int ok = 0;
        if (g >= 0 && H5Aexists(g, "slice_width") > 0) {
            hid_t at = H5Aopen(g, "slice_width", H5P_DEFAULT);
            hid_t sp = at >= 0 ? H5Aget_space(at) : -1;
            ok = sp >= 0 && H5Sget_simple_extent_npoints(sp) == 1 &&
                 H5Aread(at, H5T_NATIVE_DOUBLE, &w) >= 0 && isfinite(w) && w > 0.0;
            if (sp >= 0) H5Sclose(sp);
            if (at >= 0) H5Aclose(at);
        }
        if (g >= 0) H5Gclose(g);
        if (!ok) return why_fail(why, whylen, "axial_volume has no valid slice_width attribute");
        pr->slice_width = w;
    }
    return TB_OK;
}

static void to_hex(XXH3_state_t *h, char hex[33])
{
    XXH128_canonical_t c;
    XXH128_canonicalFromHash(&c, XXH3_128bits_digest(h));
    for (int b = 0; b < 16; b++) snprintf(hex + 2 * b, 3, "%02x", c.digest[b]);
    hex[32] = '\0';
}

/* The content checksums of an open segment: v2 into hex2, and with hex1
 * also v1. */
static int hash_file(hid_t fid, const char *path, char hex2[33], char *hex1, char *why,
                     size_t whylen)
{
    XXH3_state_t s1, s2;
    XXH3_INITSTATE(&s1);
    XXH3_INITSTATE(&s2);
    XXH3_128bits_reset(&s1);
    XXH3_128bits_reset(&s2);
    static const char tag1[] = "tumbler segment content v1", tag2[] = "tumbler segment content v2";
    XXH3_128bits_update(&s1, tag1, sizeof tag1);
    XXH3_128bits_update(&s2, tag2, sizeof tag2);
    visit v = {hex1 ? &s1 : NULL, &s2, why, whylen, TB_OK, path, "/"};
    herr_t it = H5Ovisit2(fid, H5_INDEX_NAME, H5_ITER_INC, visit_object, &v, H5O_INFO_BASIC);
    if (v.rc) return v.rc;
    if (it < 0) {
        char h5[400];
        tb_h5_error(h5, sizeof h5);
        return why_fail(why, whylen, "its objects cannot be listed (damaged?): %s", h5);
    }
    to_hex(&s2, hex2);
    if (hex1) to_hex(&s1, hex1);
    return TB_OK;
}

static int open_segment(const char *path, hid_t *fapl, hid_t *fid, char *why, size_t whylen)
{
    *fid = -1;
    *fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (*fapl < 0 || H5Pset_fclose_degree(*fapl, H5F_CLOSE_STRONG) < 0 ||
        (*fid = H5Fopen(path, H5F_ACC_RDONLY, *fapl)) < 0) {
        char h5[400];
        tb_h5_error(h5, sizeof h5);
        return why_fail(why, whylen, "does not open as HDF5: %s", h5);
    }
    return TB_OK;
}

static void close_segment(hid_t fapl, hid_t fid)
{
    if (fid >= 0) H5Fclose(fid);
    if (fapl >= 0) H5Pclose(fapl);
}

int tb_segment_verify(const char *path, int64_t first, int64_t last, const char *recorded,
                      char hex[33], int *match, tb_segment_probe *probe, char *why, size_t whylen)
{
    *match = 0;
    if (tb_h5zstd_register() < 0) return why_fail(why, whylen, "the zstd HDF5 filter did not register");
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    hid_t fapl, fid;
    char hex1[33];
    tb_segment_probe own;
    int rc = open_segment(path, &fapl, &fid, why, whylen);
    if (!rc) rc = hash_file(fid, path, hex, hex1, why, whylen);
    if (!rc) *match = !strcmp(hex, recorded) ? 2 : !strcmp(hex1, recorded) ? 1 : 0;
    /* a v1 record does not cover the attributes: those that run.h5 and
     * the analysis rely on are checked instead */
    if (!rc && (probe || *match == 1)) {
        rc = probe_segment(fid, first, last, probe ? probe : &own, why, whylen);
        if (rc && *match == 1) {
            char inner[400];
            snprintf(inner, sizeof inner, "%s", why);
            rc = why_fail(why, whylen, "%s (a segment whose recorded checksum predates attribute "
                          "coverage: its attributes are checked instead)", inner);
        }
    }
    if (rc) *match = 0;
    close_segment(fapl, fid);
    tb_h5_quiet_end(&q);
    return rc;
}

int tb_segment_inspect(const char *path, int64_t first, int64_t last, char hex[33],
                       tb_segment_probe *probe, char *why, size_t whylen)
{
    if (tb_h5zstd_register() < 0) return why_fail(why, whylen, "the zstd HDF5 filter did not register");
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    hid_t fapl, fid;
    int rc = open_segment(path, &fapl, &fid, why, whylen);
    if (!rc && hex) rc = hash_file(fid, path, hex, NULL, why, whylen);
    if (!rc && probe) rc = probe_segment(fid, first, last, probe, why, whylen);
    close_segment(fapl, fid);
    tb_h5_quiet_end(&q);
    return rc;
}
