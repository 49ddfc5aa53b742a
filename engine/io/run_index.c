#include "run_index.h"

#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define XXH_STATIC_LINKING_ONLY  /* XXH3_state_t on the stack */
#include <xxhash.h>

#include "fault.h"
#include "h5md.h"
#include "h5util.h"
#include "h5zstd.h"
#include "segment.h"
#include "frames_view.h"
#include "xdmf.h"

#define TB_INDEX_NAME "run.h5"
#define TB_INDEX_TMP ".run.h5.tmp"
#define TB_VIEW_NAME "frames.h5md"
#define TB_VIEW_TMP ".frames.h5md.tmp"
#define TB_XDMF_NAME "frames.xmf"
#define TB_XDMF_TMP ".frames.xmf.tmp"

static void put_str(XXH3_state_t *h, const char *s, size_t cap)
{
    size_t n = strnlen(s, cap);
    XXH3_128bits_update(h, s, n);
    XXH3_128bits_update(h, "", 1);
}

void tb_run_index_hash(const tb_sim *s, char hex[33])
{
    XXH3_state_t state;
    XXH3_INITSTATE(&state);
    XXH3_state_t *h = &state;
    XXH3_128bits_reset(h);
    static const char tag[] = "tumbler run index v1";
    XXH3_128bits_update(h, tag, sizeof tag);
    int64_t head[3] = {TB_OUTPUT_FORMAT, s->n, s->nsegments};
    XXH3_128bits_update(h, head, sizeof head);
    for (int64_t k = 0; k < s->nsegments; k++) {
        const tb_segment *g = &s->segments[k];
        put_str(h, g->name, sizeof g->name);
        int64_t steps[2] = {g->first_step, g->last_step};
        XXH3_128bits_update(h, steps, sizeof steps);
        put_str(h, g->checksum, sizeof g->checksum);
    }
    XXH128_canonical_t c;
    XXH128_canonicalFromHash(&c, XXH3_128bits_digest(h));
    for (int b = 0; b < 16; b++) snprintf(hex + 2 * b, 3, "%02x", c.digest[b]);
    hex[32] = '\0';
}

/* 1 when path opens and records the list hash `want`. */
static int index_current(const char *path, const char *want)
{
    if (access(path, R_OK) != 0) return 0;
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (fid < 0) return 0;
    int same = 0;
    if (H5Aexists(fid, "segments_hash") > 0) {
        hid_t a = H5Aopen(fid, "segments_hash", H5P_DEFAULT);
        hid_t t = a >= 0 ? H5Aget_type(a) : -1;
        char got[64] = "";
        if (t >= 0 && H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) == 0 &&
            H5Tget_size(t) < sizeof got && H5Aread(a, t, got) >= 0)
            same = strcmp(got, want) == 0;
        if (t >= 0) H5Tclose(t);
        if (a >= 0) H5Aclose(a);
    }
    H5Fclose(fid);
    return same;
}

/* One virtual dataset GROUP/DNAME concatenating the segments marked in use
 * along axis 0: rank dims, tail = dims[1..]. Unmapped elements (a source
 * that has gone missing) read as -1 (integers) or NaN. */
int tb_run_index_vds(tb_h5w *w, hid_t g, const char *group, const char *dname, hid_t ftype,
                     int is_int, int rank, const int64_t *tail, int64_t total, const tb_sim *s,
                     const tb_segment_probe *pr, const char *use, int k)
{
    if (w->rc) return w->rc;
    hsize_t vdims[3] = {(hsize_t)total, rank > 1 ? (hsize_t)tail[0] : 1, rank > 2 ? (hsize_t)tail[1] : 1};
    char src[160];
    snprintf(src, sizeof src, "%s/%s", group, dname);
    hid_t vspace = H5Screate_simple(rank, vdims, NULL), dcpl = H5Pcreate(H5P_DATASET_CREATE), d = -1;
    int64_t ifill = -1;
    double ffill = NAN;
    if (vspace < 0 || dcpl < 0 || H5Pset_obj_track_times(dcpl, 0) < 0 ||
        (is_int ? H5Pset_fill_value(dcpl, H5T_NATIVE_INT64, &ifill)
                : H5Pset_fill_value(dcpl, H5T_NATIVE_DOUBLE, &ffill)) < 0) {
        tb_h5w_fail(w, src);
        goto done;
    }
    hsize_t off = 0;
    for (int64_t i = 0; i < s->nsegments; i++) {
        if (!use[i]) continue;
        hsize_t sdims[3] = {(hsize_t)pr[i].series[k].t, vdims[1], vdims[2]};
        hsize_t start[3] = {off, 0, 0};
        hid_t sspace = H5Screate_simple(rank, sdims, NULL);
        herr_t ok = sspace >= 0 ? H5Sselect_hyperslab(vspace, H5S_SELECT_SET, start, NULL, sdims, NULL) : -1;
        /* the source named relative to run.h5's folder, where it is */
        if (ok >= 0) ok = H5Pset_virtual(dcpl, vspace, s->segments[i].name, src, sspace);
        if (sspace >= 0) H5Sclose(sspace);
        if (ok < 0) {
            tb_h5w_fail(w, src);
            goto done;
        }
        off += sdims[0];
    }
    if (H5Sselect_all(vspace) < 0 ||
        (d = H5Dcreate2(g, dname, ftype, vspace, H5P_DEFAULT, dcpl, H5P_DEFAULT)) < 0)
        tb_h5w_fail(w, src);
done:
    if (d >= 0) H5Dclose(d);
    if (dcpl >= 0) H5Pclose(dcpl);
    if (vspace >= 0) H5Sclose(vspace);
    return w->rc;
}

int64_t tb_run_index_use(int k, const tb_sim *s, const tb_segment_probe *pr, char *use,
                         int64_t *ref_out, int64_t *skipped_out, int64_t *first_skipped_out)
{
    int64_t ref = -1;
    for (int64_t i = 0; i < s->nsegments; i++)
        if (pr[i].series[k].present) ref = i;
    int64_t total = 0, skipped = 0, first_skipped = -1;
    for (int64_t i = 0; i < s->nsegments; i++) {
        const tb_series_shape *sh = &pr[i].series[k];
        use[i] = 0;
        if (ref < 0) continue;
        const tb_series_shape *rs = &pr[ref].series[k];
        use[i] = sh->present && sh->rank == rs->rank &&
                 (sh->rank < 2 || sh->dims[1] == rs->dims[1]) &&
                 (sh->rank < 3 || sh->dims[2] == rs->dims[2]) &&
                 (k != TB_SERIES_AXIAL_VOLUME || pr[i].slice_width == pr[ref].slice_width);
        if (use[i]) total += sh->t;
        else if (sh->present && skipped++ == 0) first_skipped = i;
    }
    if (ref_out) *ref_out = ref;
    if (skipped_out) *skipped_out = skipped;
    if (first_skipped_out) *first_skipped_out = first_skipped;
    return total;
}

/* Series k of run.h5: the segments whose value has the shape of the newest
 * one's (and, for axial_volume, its slice width). */
static int write_series(tb_h5w *w, hid_t fid, int k, const tb_sim *s, const tb_segment_probe *pr,
                        char *use)
{
    const tb_series_info *si = &tb_series[k];
    int64_t ref, skipped, first_skipped;
    int64_t total = tb_run_index_use(k, s, pr, use, &ref, &skipped, &first_skipped);
    if (ref < 0) return w->rc;
    const tb_series_shape *rs = &pr[ref].series[k];
    if (skipped)
        fprintf(stderr, "tumbler: warning: %s: %lld segment(s) from %s on have a different shape "
                "(was [output] slice_width changed?); run.h5 maps only those shaped like %s: read "
                "the others directly\n", si->group, (long long)skipped,
                s->segments[first_skipped].name, s->segments[ref].name);
    hid_t g = tb_h5md_series_group(w, fid, k);
    if (k == TB_SERIES_AXIAL_VOLUME) tb_h5md_axial_attrs(w, g, s, pr[ref].slice_width, rs->dims[2]);
    tb_run_index_vds(w, g, si->group, "step", H5T_STD_I64LE, 1, 1, NULL, total, s, pr, use, k);
    tb_run_index_vds(w, g, si->group, "time", H5T_IEEE_F64LE, 0, 1, NULL, total, s, pr, use, k);
    tb_run_index_vds(w, g, si->group, "value", tb_series_ftype(k), si->is_int, si->rank, rs->dims + 1,
                     total, s, pr, use, k);
    if (g >= 0) H5Gclose(g);
    return w->rc;
}

static int write_index_file(const tb_sim *s, const tb_segment_probe *pr, char *use, const char *tmp,
                            const char *hex, tb_error *err)
{
    tb_h5w w = {tmp, "run index", err, TB_OK, {NULL}};
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    hid_t fid = tb_h5w_create(&w, tmp);
    tb_h5md_write_header(&w, fid, s);
    tb_h5w_attr_str(&w, fid, "segments_hash", hex);
    tb_h5w_attr_i64(&w, fid, "nsegments", s->nsegments);
    if (!w.rc) tb_fault_point("index-write");
    for (int k = 0; k < TB_NSERIES; k++) write_series(&w, fid, k, s, pr, use);
    tb_h5w_close(&w, &fid);
    tb_h5_quiet_end(&q);
    return w.rc;
}

/* What each segment holds (the continuity check has vouched for them). */
static int probe_all(const tb_sim *s, const char *outdir, const char *what, tb_segment_probe *pr,
                     tb_error *err)
{
    for (int64_t i = 0; i < s->nsegments; i++) {
        char path[TB_PATH_MAX + 128], why[600];
        snprintf(path, sizeof path, "%s/%s", outdir, s->segments[i].name);
        if (tb_segment_inspect(path, s->segments[i].first_step, s->segments[i].last_step, NULL, &pr[i],
                               why, sizeof why))
            return tb_fail(err, TB_EINVAL, "cannot write %s: segment %s: %s", what, path, why);
    }
    return TB_OK;
}

/* tmp -> fsync -> rename to path; tmp removed on failure. */
static int publish(int rc, const char *tmp, const char *path, const char *what, const char *fault,
                   tb_error *err)
{
    if (!rc && tb_fsync_path(tmp, O_RDONLY) != 0)
        rc = tb_fail(err, TB_EIO, "cannot write %s %s: fsync: %s", what, tmp, strerror(errno));
    if (!rc && fault) tb_fault_point(fault);
    if (!rc && rename(tmp, path) != 0)
        rc = tb_fail(err, TB_EIO, "cannot write %s %s: rename from %s: %s", what, path, tmp,
                     strerror(errno));
    if (rc) unlink(tmp);
    return rc;
}

int tb_run_index_write(const tb_sim *s, const char *outdir, int force, tb_error *err)
{
    char path[TB_PATH_MAX + 64], tmp[TB_PATH_MAX + 64], hex[33];
    char vpath[TB_PATH_MAX + 64], vtmp[TB_PATH_MAX + 64], xpath[TB_PATH_MAX + 64],
        xtmp[TB_PATH_MAX + 64];
    int w1 = snprintf(path, sizeof path, "%s/" TB_INDEX_NAME, outdir);
    int w2 = snprintf(tmp, sizeof tmp, "%s/" TB_INDEX_TMP, outdir);
    int w3 = snprintf(vpath, sizeof vpath, "%s/" TB_VIEW_NAME, outdir);
    int w4 = snprintf(vtmp, sizeof vtmp, "%s/" TB_VIEW_TMP, outdir);
    int w5 = snprintf(xpath, sizeof xpath, "%s/" TB_XDMF_NAME, outdir);
    int w6 = snprintf(xtmp, sizeof xtmp, "%s/" TB_XDMF_TMP, outdir);
    if (w1 < 0 || w2 < 0 || w3 < 0 || w4 < 0 || w5 < 0 || w6 < 0 || (size_t)w1 >= sizeof path ||
        (size_t)w2 >= sizeof tmp || (size_t)w3 >= sizeof vpath || (size_t)w4 >= sizeof vtmp ||
        (size_t)w5 >= sizeof xpath || (size_t)w6 >= sizeof xtmp)
        return tb_fail(err, TB_EINVAL, "output folder path too long: %s", outdir);
    tb_run_index_hash(s, hex);
    if (tb_h5zstd_register() < 0)
        return tb_fail(err, TB_EIO, "cannot write run index %s: the zstd HDF5 filter did not register", path);
    int index_ok = 0, view_ok = 0, xdmf_ok = 0;
    if (!force) {
        tb_h5_quiet q;
        tb_h5_quiet_begin(&q);
        index_ok = index_current(path, hex);
        view_ok = index_current(vpath, hex);
        tb_h5_quiet_end(&q);
        xdmf_ok = tb_xdmf_current(xpath, hex);
        if (index_ok && view_ok && xdmf_ok) return TB_OK;
    }
    int64_t n = s->nsegments;
    tb_segment_probe *pr = calloc((size_t)(n ? n : 1), sizeof *pr);
    char *use = calloc((size_t)(n ? n : 1), 1);
    int rc = !pr || !use ? tb_fail(err, TB_ENOMEM, "cannot write run index %s: out of memory", tmp)
                         : probe_all(s, outdir, "run index", pr, err);
    /* run.h5 first: the views read through it (frames.xmf) or mirror it */
    if (!rc && !index_ok) {
        rc = write_index_file(s, pr, use, tmp, hex, err);
        rc = publish(rc, tmp, path, "run index", "index-rename", err);
        if (!rc) tb_fault_point("index-dirsync");
    }
    if (!rc && !view_ok) {
        rc = tb_frames_view_write(s, pr, use, vtmp, hex, err);
        rc = publish(rc, vtmp, vpath, "frames view", NULL, err);
    }
    if (!rc && !xdmf_ok) {
        rc = tb_xdmf_write(s, outdir, pr, use, xtmp, hex, err);
        rc = publish(rc, xtmp, xpath, "XDMF sidecar", NULL, err);
    }
    free(pr);
    free(use);
    if (rc) return rc;
    if (tb_fsync_path(outdir, O_RDONLY | O_DIRECTORY) != 0)
        return tb_fail(err, TB_EIO, "run index %s written but folder %s not synced: %s", path, outdir,
                       strerror(errno));
    return TB_OK;
}
