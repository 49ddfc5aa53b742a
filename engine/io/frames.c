#include "frames.h"

#include <dirent.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5util.h"
#include "h5zstd.h"
#include "segment.h"

/* [choice] At most 2^28 frames in one file: their steps and times (16 bytes
 * each) then take 4 GiB; a run records a few thousand. */
#define TB_FRAMES_MAX ((int64_t)1 << 28)

#define POSITION "/particles/all/position"
#define VELOCITY "/particles/all/velocity"

void tb_frames_list_free(tb_frame_list *fl)
{
    free(fl->f);
    free(fl->path);
    fl->f = NULL;
    fl->path = NULL;
    fl->n = 0;
    fl->nfiles = 0;
}

void tb_frame_free(tb_frame *fr)
{
    free(fr->id);
    free(fr->species);
    free(fr->diameter);
    free(fr->pos);
    free(fr->vel);
    free(fr->omega);
    memset(fr, 0, sizeof *fr);
}

/* A rank-1 dataset of at most `most` elements read whole as mtype; its
 * length into *len. NULL when absent or unreadable. */
static void *read_1d(hid_t loc, const char *name, hid_t mtype, size_t esize, int64_t most,
                     int64_t *len)
{
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) return NULL;
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0) return NULL;
    hid_t sp = H5Dget_space(d);
    hsize_t dims[1] = {0};
    void *buf = NULL;
    if (sp >= 0 && H5Sget_simple_extent_ndims(sp) == 1 && H5Sget_simple_extent_dims(sp, dims, NULL) == 1 &&
        (int64_t)dims[0] <= most) {
        buf = malloc(dims[0] ? dims[0] * esize : 1);
        if (buf && H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
            free(buf);
            buf = NULL;
        }
        *len = (int64_t)dims[0];
    }
    if (sp >= 0) H5Sclose(sp);
    H5Dclose(d);
    return buf;
}

static int read_attr_f64(hid_t loc, const char *name, double *v)
{
    if (H5Aexists(loc, name) <= 0) return 0;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0) return 0;
    hid_t sp = H5Aget_space(a);
    int ok = sp >= 0 && H5Sget_simple_extent_npoints(sp) == 1 &&
             H5Aread(a, H5T_NATIVE_DOUBLE, v) >= 0;
    if (sp >= 0) H5Sclose(sp);
    H5Aclose(a);
    return ok;
}

static int add_path(tb_frame_list *fl, const char *path, tb_error *err)
{
    void *np = realloc(fl->path, (size_t)(fl->nfiles + 1) * sizeof *fl->path);
    if (!np) return tb_fail(err, TB_ENOMEM, "%s: out of memory listing frames", path);
    fl->path = np;
    snprintf(fl->path[fl->nfiles], sizeof fl->path[0], "%s", path);
    return fl->nfiles++, TB_OK;
}

/* Appends the frames of the file at path with a step above `after` (the
 * steps a file maps from a missing source read as -1: passed over). *last
 * gets the largest step listed. 0 with nothing added when the file holds
 * no frames or cannot be read (*readable = 0). */
static int add_file(tb_frame_list *fl, const char *path, int64_t after, int64_t *last, int *readable,
                    tb_error *err)
{
    *readable = 0;
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (fid < 0) return TB_OK;
    *readable = 1;
    double dt;
    if (!(fl->dt > 0.0) && read_attr_f64(fid, "dt", &dt) && isfinite(dt) && dt > 0.0) fl->dt = dt;
    int64_t t = 0, tt = 0, tv = 0;
    int64_t *step = NULL, *vstep = NULL;
    double *time = NULL;
    int rc = TB_OK;
    if (H5Lexists(fid, "/particles", H5P_DEFAULT) > 0 && H5Lexists(fid, "/particles/all", H5P_DEFAULT) > 0 &&
        H5Lexists(fid, POSITION, H5P_DEFAULT) > 0) {
        step = read_1d(fid, POSITION "/step", H5T_NATIVE_INT64, 8, TB_FRAMES_MAX, &t);
        time = read_1d(fid, POSITION "/time", H5T_NATIVE_DOUBLE, 8, TB_FRAMES_MAX, &tt);
        if (H5Lexists(fid, VELOCITY, H5P_DEFAULT) > 0)
            vstep = read_1d(fid, VELOCITY "/step", H5T_NATIVE_INT64, 8, TB_FRAMES_MAX, &tv);
    }
    H5Fclose(fid);
    if (step && time && tt == t) {
        int file = fl->nfiles, added = 0;
        int64_t v = 0;
        tb_frame_ref *nf = realloc(fl->f, (size_t)(fl->n + t + 1) * sizeof *nf);
        if (!nf) rc = tb_fail(err, TB_ENOMEM, "%s: out of memory listing frames", path);
        else fl->f = nf;
        for (int64_t r = 0; r < t && !rc; r++) {
            if (step[r] <= after || (fl->n > 0 && step[r] <= fl->f[fl->n - 1].step)) continue;
            while (vstep && v < tv && vstep[v] < step[r]) v++;
            fl->f[fl->n++] = (tb_frame_ref){step[r], time[r], r,
                                            vstep && v < tv && vstep[v] == step[r] ? v : -1, file};
            *last = step[r];
            added = 1;
        }
        if (!rc && added) rc = add_path(fl, path, err);
    }
    free(step);
    free(time);
    free(vstep);
    return rc;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int tb_frames_list(const char *rundir, tb_frame_list *fl, tb_error *err)
{
    memset(fl, 0, sizeof *fl);
    char outdir[TB_PATH_MAX + 16];
    snprintf(outdir, sizeof outdir, "%s/output", rundir);
    snprintf(fl->index_path, sizeof fl->index_path, "%s/run.h5", outdir);
    if (tb_h5zstd_register() < 0)
        return tb_fail(err, TB_EIO, "%s: the zstd HDF5 filter did not register", fl->index_path);
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    int64_t last = 0;
    int rc = add_file(fl, fl->index_path, 0, &last, &fl->index_ok, err);
    int index_files = fl->nfiles;
    /* the segments past what run.h5 maps, in step order (their names sort
     * so): an index not rebuilt yet after a kill, or none at all */
    DIR *d = rc ? NULL : opendir(outdir);
    char **names = NULL;
    size_t nn = 0, cap = 0;
    struct dirent *e;
    while (d && !rc && (e = readdir(d))) {
        int64_t a, b;
        if (!tb_segment_parse_name(e->d_name, &a, &b) || b <= last) continue;
        if (nn == cap) {
            cap = cap ? 2 * cap : 16;
            char **nw = realloc(names, cap * sizeof *names);
            if (!nw) { rc = tb_fail(err, TB_ENOMEM, "%s: out of memory listing frames", outdir); break; }
            names = nw;
        }
        if (!(names[nn] = strdup(e->d_name))) { rc = tb_fail(err, TB_ENOMEM, "out of memory"); break; }
        nn++;
    }
    if (d) closedir(d);
    if (names) qsort(names, nn, sizeof *names, cmp_str);
    for (size_t k = 0; k < nn; k++) {
        char path[TB_PATH_MAX + 64];
        snprintf(path, sizeof path, "%s/%s", outdir, names[k]);
        int readable = 0;
        if (!rc) rc = add_file(fl, path, last, &last, &readable, err);
        free(names[k]);
    }
    free(names);
    fl->nsegments_read = fl->nfiles - index_files;
    tb_h5_quiet_end(&q);
    if (rc) tb_frames_list_free(fl);
    return rc;
}

int64_t tb_frames_find(const tb_frame_list *fl, int64_t step)
{
    int64_t lo = 0, hi = fl->n;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (fl->f[mid].step < step) lo = mid + 1;
        else hi = mid;
    }
    return lo < fl->n && fl->f[lo].step == step ? lo : -1;
}

/* Row `row` of the [T, N, 3] float32 series at group into out (as double). */
static int read_row(hid_t fid, const char *group, int64_t row, int64_t n, tb_vec3 *out,
                    const char *path, int64_t step, tb_error *err)
{
    char name[128];
    snprintf(name, sizeof name, "%s/value", group);
    hid_t d = H5Dopen2(fid, name, H5P_DEFAULT);
    hid_t sp = d >= 0 ? H5Dget_space(d) : -1;
    hsize_t dims[3] = {0, 0, 0};
    int rc = TB_OK;
    if (sp < 0 || H5Sget_simple_extent_ndims(sp) != 3 || H5Sget_simple_extent_dims(sp, dims, NULL) != 3 ||
        (int64_t)dims[0] <= row || (int64_t)dims[1] != n || dims[2] != 3) {
        rc = tb_fail(err, TB_EINVAL, "%s: %s: not a [T, %lld, 3] series holding row %lld (step %lld)",
                     path, name, (long long)n, (long long)row, (long long)step);
    } else {
        /* float32 on file, widened exactly by HDF5 (and a float64 series
         * of another writer kept whole) */
        double *buf = &out[0].x;
        hsize_t start[3] = {(hsize_t)row, 0, 0}, count[3] = {1, (hsize_t)n, 3};
        hid_t ms = H5Screate_simple(3, count, NULL);
        char h5[512];
        if (ms < 0 || H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
                   H5Dread(d, H5T_NATIVE_DOUBLE, ms, sp, H5P_DEFAULT, buf) < 0) {
            tb_h5_error(h5, sizeof h5);
            rc = tb_fail(err, TB_EIO, "%s: %s: cannot read the frame at step %lld: %s", path, name,
                         (long long)step, h5);
        } else {
            for (int64_t p = 0; p < n && !rc; p++) {
                if (!isfinite(out[p].x) || !isfinite(out[p].y) || !isfinite(out[p].z))
                    rc = tb_fail(err, TB_EINVAL, "%s: %s: the frame at step %lld is not whole (particle "
                                 "%lld reads %g, %g, %g: a segment run.h5 maps is missing?)", path, name,
                                 (long long)step, (long long)p, out[p].x, out[p].y, out[p].z);
            }
        }
        if (ms >= 0) H5Sclose(ms);
    }
    if (sp >= 0) H5Sclose(sp);
    if (d >= 0) H5Dclose(d);
    return rc;
}

/* A time-independent element: a dataset [N], or (H5MD allows either) an
 * element group whose value is [T, N]: its first row. */
static void *read_static(hid_t fid, const char *name, hid_t mtype, size_t esize, int64_t *len)
{
    char vname[128];
    snprintf(vname, sizeof vname, "%s/value", name);
    if (H5Lexists(fid, name, H5P_DEFAULT) <= 0) return NULL;
    H5O_info_t info;
    if (H5Oget_info_by_name2(fid, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return NULL;
    if (info.type == H5O_TYPE_DATASET) return read_1d(fid, name, mtype, esize, INT32_MAX, len);
    if (info.type != H5O_TYPE_GROUP || H5Lexists(fid, vname, H5P_DEFAULT) <= 0) return NULL;
    hid_t d = H5Dopen2(fid, vname, H5P_DEFAULT);
    hid_t sp = d >= 0 ? H5Dget_space(d) : -1;
    hsize_t dims[2] = {0, 0};
    void *buf = NULL;
    if (sp >= 0 && H5Sget_simple_extent_ndims(sp) == 2 && H5Sget_simple_extent_dims(sp, dims, NULL) == 2 &&
        dims[0] >= 1 && dims[1] <= INT32_MAX) {
        hsize_t start[2] = {0, 0}, count[2] = {1, dims[1]};
        hid_t ms = H5Screate_simple(2, count, NULL);
        buf = malloc(dims[1] ? dims[1] * esize : 1);
        if (!buf || ms < 0 || H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
            H5Dread(d, mtype, ms, sp, H5P_DEFAULT, buf) < 0) {
            free(buf);
            buf = NULL;
        }
        if (ms >= 0) H5Sclose(ms);
        *len = (int64_t)dims[1];
    }
    if (sp >= 0) H5Sclose(sp);
    if (d >= 0) H5Dclose(d);
    return buf;
}

int tb_frame_read(const tb_frame_list *fl, int64_t k, const tb_scene *sc, tb_frame *fr, tb_error *err)
{
    memset(fr, 0, sizeof *fr);
    const tb_frame_ref *ref = &fl->f[k];
    const char *path = fl->path[ref->file];
    snprintf(fr->source, sizeof fr->source, "%s", path);
    fr->step = ref->step;
    fr->time = ref->time;
    fr->dt = fl->dt;
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    int rc = TB_OK;
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (fid < 0) {
        rc = tb_fail(err, TB_EIO, "%s: cannot open", path);
        goto done;
    }
    int64_t n = 0, n2 = 0, n3 = 0;
    fr->species = read_static(fid, "/particles/all/species", H5T_NATIVE_INT32, 4, &n);
    fr->diameter = read_static(fid, "/particles/all/diameter", H5T_NATIVE_DOUBLE, 8, &n2);
    fr->id = read_static(fid, "/particles/all/id", H5T_NATIVE_INT32, 4, &n3);
    if (!fr->species || !fr->diameter || !fr->id || n2 != n || n3 != n) {
        rc = tb_fail(err, TB_EINVAL, "%s: /particles/all: species, diameter and id missing, unreadable "
                     "or of different lengths", path);
        goto done;
    }
    fr->n = n;
    for (int64_t p = 0; p < n; p++) {
        if (fr->species[p] < 0 || fr->species[p] >= sc->nspecies) {
            rc = tb_fail(err, TB_EINVAL, "%s: particle %lld has species %d; the scene %s has %d species",
                         path, (long long)p, fr->species[p], sc->path, sc->nspecies);
            goto done;
        }
        if (!(fr->diameter[p] > 0.0) || !isfinite(fr->diameter[p])) {
            rc = tb_fail(err, TB_EINVAL, "%s: particle %lld has diameter %g", path, (long long)p,
                         fr->diameter[p]);
            goto done;
        }
    }
    fr->pos = malloc((size_t)(n ? n : 1) * sizeof *fr->pos);
    if (ref->vel_row >= 0) fr->vel = malloc((size_t)(n ? n : 1) * sizeof *fr->vel);
    if (!fr->pos || (ref->vel_row >= 0 && !fr->vel)) {
        rc = tb_fail(err, TB_ENOMEM, "%s: out of memory", path);
        goto done;
    }
    rc = read_row(fid, POSITION, ref->row, n, fr->pos, path, ref->step, err);
    if (!rc && fr->vel) rc = read_row(fid, VELOCITY, ref->vel_row, n, fr->vel, path, ref->step, err);
done:
    if (fid >= 0) H5Fclose(fid);
    tb_h5_quiet_end(&q);
    if (rc) tb_frame_free(fr);
    return rc;
}

int tb_frame_from_sim(const tb_sim *s, const char *source, tb_frame *fr, tb_error *err)
{
    memset(fr, 0, sizeof *fr);
    size_t n = (size_t)(s->n ? s->n : 1);
    fr->id = malloc(n * sizeof *fr->id);
    fr->species = malloc(n * sizeof *fr->species);
    fr->diameter = malloc(n * sizeof *fr->diameter);
    fr->pos = malloc(n * sizeof *fr->pos);
    fr->vel = malloc(n * sizeof *fr->vel);
    fr->omega = malloc(n * sizeof *fr->omega);
    if (!fr->id || !fr->species || !fr->diameter || !fr->pos || !fr->vel || !fr->omega) {
        tb_frame_free(fr);
        return tb_fail(err, TB_ENOMEM, "%s: out of memory", source);
    }
    fr->n = s->n;
    fr->step = s->step;
    fr->dt = s->dt;
    fr->time = tb_sim_time(s);
    snprintf(fr->source, sizeof fr->source, "%s", source);
    for (int64_t p = 0; p < s->n; p++) {
        fr->id[p] = s->id[p];
        fr->species[p] = s->species[p];
        fr->diameter[p] = s->diameter[p];
        fr->pos[p] = s->pos[p];
        fr->vel[p] = s->vel[p];
        fr->omega[p] = s->omega[p];
    }
    return TB_OK;
}
