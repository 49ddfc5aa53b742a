/* Run output: the sampling schedule, the samples in memory until the next
 * checkpoint, the segment files, and the continuity check at the start of
 * an advance (docs/output.md). The H5MD layout is h5md.c's, run.h5 is
 * run_index.c's, the records in the checkpoint are ckpt_output.c's. */
#include "output.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "checkpoint.h"
#include "energy.h"
#include "fault.h"
#include "h5md.h"
#include "h5util.h"
#include "h5zstd.h"
#include "profile.h"
#include "run_index.h"
#include "segment.h"

#define TB_SEG_WHY 600

/* One time series in memory: t samples of row bytes each. */
typedef struct series_buf {
    int64_t t, cap;
    int64_t *step;
    double *time;
    unsigned char *value;
    size_t row;
} series_buf;

struct tb_output {
    char rundir[TB_PATH_MAX];
    char outdir[TB_PATH_MAX + 16];
    tb_output_spec spec;
    int turns;                /* omega > 0: revolutions exist */
    int64_t nslices;
    double slice_width;
    int64_t seg_first;        /* first step of the segment being gathered */
    int64_t next;             /* the next step at which a sample is due */
    series_buf series[TB_NSERIES];
    double *profile;          /* scratch, nspecies x nslices */
    float *frame;             /* scratch, N x 3 */
};

/* ------------------------------------------------------------- schedule */

static int64_t next_multiple(int64_t every, int64_t st)
{
    if (every <= 0) return INT64_MAX;
    int64_t q = st / every + 1;
    return q > INT64_MAX / every ? INT64_MAX : q * every;
}

/* The first step after st at which anything is sampled. */
static int64_t next_due(const tb_output *o, const tb_sim *s, int64_t st)
{
    int64_t next = INT64_MAX;
    if (o->turns) next = tb_sim_rev_end_step(s, tb_sim_revs_done_at(s, st) + 1);  /* scalars, every revolution */
    int64_t a = next_multiple(o->spec.profile_every_steps, st);
    int64_t b = next_multiple(o->spec.frame_every_steps, st);
    if (a < next) next = a;
    if (b < next) next = b;
    return next;
}

/* ------------------------------------------------------------- buffers */

static int buf_push(series_buf *b, int64_t step, double time, const void *row, tb_error *err)
{
    if (b->t == b->cap) {
        int64_t cap = b->cap ? 2 * b->cap : 8;
        int64_t *st = realloc(b->step, (size_t)cap * sizeof *st);
        if (st) b->step = st;
        double *tm = st ? realloc(b->time, (size_t)cap * sizeof *tm) : NULL;
        if (tm) b->time = tm;
        unsigned char *v = tm ? realloc(b->value, (size_t)cap * b->row) : NULL;
        if (!v) return tb_fail(err, TB_ENOMEM, "out of memory keeping %lld samples of %zu bytes "
                               "until the next checkpoint (step %lld)", (long long)cap, b->row,
                               (long long)step);
        b->value = v;
        b->cap = cap;
    }
    b->step[b->t] = step;
    b->time[b->t] = time;
    memcpy(b->value + (size_t)b->t * b->row, row, b->row);
    b->t++;
    return TB_OK;
}

int64_t tb_output_pending(const tb_output *o)
{
    int64_t n = 0;
    for (int k = 0; k < TB_NSERIES; k++) n += o->series[k].t;
    return n;
}

/* ------------------------------------------------------------- sampling */

/* Particle-boundary contacts at the current positions, by the tests of
 * wall.c: the curved wall, and each end plate. */
static int64_t wall_contacts(const tb_sim *s)
{
    double R = 0.5 * s->scene.diameter, L = s->scene.length;
    int64_t c = 0;
    for (int64_t p = 0; p < s->n; p++) {
        tb_vec3 r = s->pos[p];
        double a = 0.5 * s->dcontact[p], rho = sqrt(r.x * r.x + r.y * r.y);
        c += rho + a - R > 0.0 && rho > 0.0;
        c += a - r.z > 0.0;
        c += r.z + a - L > 0.0;
    }
    return c;
}

static int64_t pair_contacts(const tb_sim *s)
{
    int64_t c = 0;
    for (int64_t k = 0; k < s->pairs.n; k++) c += s->pairs.contact[k] == TB_TOUCH;
    return c;
}

/* The reference of the next revolution's residual: the state now. */
static void take_reference(tb_sim *s, double energy)
{
    s->sample_ref.valid = 1;
    s->sample_ref.step = s->step;
    s->sample_ref.energy = energy;
    s->sample_ref.work_wall = s->work_wall;
    s->sample_ref.work_growth = s->work_growth;
    s->sample_ref.dissipated = s->dissipated;
}

static int sample_scalars(tb_output *o, tb_sim *s, tb_error *err)
{
    tb_energy e = tb_energy_compute(s);
    double total = tb_energy_total(e);
    /* the revolution's balance: energy.c's formula, the closing line's and
     * the guard's, over the changes since take_reference */
    double residual = tb_energy_residual(total - s->sample_ref.energy,
                                         s->work_wall - s->sample_ref.work_wall,
                                         s->work_growth - s->sample_ref.work_growth,
                                         s->dissipated - s->sample_ref.dissipated,
                                         tb_energy_scale(s));
    double v[] = {e.kinetic, e.rotational, e.potential, e.elastic, residual, s->max_overlap};
    int64_t c[] = {pair_contacts(s), wall_contacts(s)};
    double t = tb_sim_time(s);
    int rc = TB_OK;
    for (int k = 0; k < 6 && !rc; k++)
        rc = buf_push(&o->series[TB_SERIES_KINETIC + k], s->step, t, &v[k], err);
    for (int k = 0; k < 2 && !rc; k++)
        rc = buf_push(&o->series[TB_SERIES_PAIR_CONTACTS + k], s->step, t, &c[k], err);
    if (rc) return rc;
    /* the next revolution starts here; output owns max_overlap */
    s->max_overlap = 0.0;
    take_reference(s, total);
    return TB_OK;
}

static int sample_frame(tb_output *o, const tb_sim *s, tb_error *err)
{
    double t = tb_sim_time(s);
    for (int64_t p = 0; p < s->n; p++) {
        o->frame[3 * p] = (float)s->pos[p].x;
        o->frame[3 * p + 1] = (float)s->pos[p].y;
        o->frame[3 * p + 2] = (float)s->pos[p].z;
    }
    int rc = buf_push(&o->series[TB_SERIES_POSITION], s->step, t, o->frame, err);
    if (rc || !o->spec.frame_velocities) return rc;
    for (int64_t p = 0; p < s->n; p++) {
        o->frame[3 * p] = (float)s->vel[p].x;
        o->frame[3 * p + 1] = (float)s->vel[p].y;
        o->frame[3 * p + 2] = (float)s->vel[p].z;
    }
    return buf_push(&o->series[TB_SERIES_VELOCITY], s->step, t, o->frame, err);
}

int tb_output_sample(tb_sim *s, void *ctx, tb_error *err)
{
    tb_output *o = ctx;
    if (s->step < o->next) return TB_OK;
    const tb_output_spec *sp = &o->spec;
    int64_t st = s->step, k = 0;
    int rev = 0;
    if (o->turns) {
        k = tb_sim_revs_done_at(s, st);
        rev = k >= 1 && tb_sim_rev_end_step(s, k) == st;
    }
    int profile = (rev && sp->profile_every > 0 && k % sp->profile_every == 0) ||
                  (sp->profile_every_steps > 0 && st % sp->profile_every_steps == 0);
    int dense = rev && sp->frame_dense_every > 0 && k >= sp->frame_dense_from &&
                k <= sp->frame_dense_to && (k - sp->frame_dense_from) % sp->frame_dense_every == 0;
    int frame = (rev && sp->frame_every > 0 && k % sp->frame_every == 0) || dense ||
                (sp->frame_every_steps > 0 && st % sp->frame_every_steps == 0);
    /* the scalars: every revolution end; without revolutions, with every
     * profile or frame */
    int scalars = rev || (!o->turns && (profile || frame));
    int rc = TB_OK;
    if (scalars) rc = sample_scalars(o, s, err);
    if (!rc && profile && s->scene.nspecies > 0) {
        tb_profile_axial(s, o->nslices, o->slice_width, o->profile);
        rc = buf_push(&o->series[TB_SERIES_AXIAL_VOLUME], st, tb_sim_time(s), o->profile, err);
    }
    if (!rc && frame && s->n > 0) rc = sample_frame(o, s, err);
    o->next = next_due(o, s, st);
    return rc;
}

/* ------------------------------------------------------------- segments */

static int write_series(tb_h5w *w, hid_t fid, const tb_output *o, const tb_sim *s, int k)
{
    const series_buf *b = &o->series[k];
    const tb_series_info *si = &tb_series[k];
    if (b->t == 0) return w->rc;
    hid_t g = tb_h5md_series_group(w, fid, k);
    if (k == TB_SERIES_AXIAL_VOLUME) tb_h5md_axial_attrs(w, g, s, o->slice_width, o->nslices);
    hsize_t t = (hsize_t)b->t;
    const int z = tb_h5md_compression(s);
    tb_h5w_dataset_c(w, z, g, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, &t, &t, b->step);
    tb_h5w_dataset_c(w, z, g, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &t, &t, b->time);
    hsize_t dims[3] = {t, 1, 1}, chunk[3] = {t, 1, 1};
    if (si->is_frame) {
        dims[1] = (hsize_t)s->n;
        dims[2] = 3;
    } else if (k == TB_SERIES_AXIAL_VOLUME) {
        dims[1] = (hsize_t)s->scene.nspecies;
        dims[2] = (hsize_t)o->nslices;
    }
    if (si->rank == 3) {   /* one frame, one profile per chunk */
        chunk[0] = 1;
        chunk[1] = dims[1];
        chunk[2] = dims[2];
    }
    tb_h5w_dataset_c(w, z, g, "value", tb_series_ftype(k), tb_series_mtype(k), si->rank, dims,
                     chunk, b->value);
    if (g >= 0) H5Gclose(g);
    return w->rc;
}

static int write_segment_file(const tb_output *o, const tb_sim *s, const char *tmp, int64_t first,
                              tb_error *err)
{
    tb_h5w w = {tmp, "segment", err, TB_OK, {NULL}};
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    hid_t fid = tb_h5w_create(&w, tmp);
    tb_h5md_write_header(&w, fid, s);
    tb_h5w_attr_i64(&w, fid, "first_step", first);
    tb_h5w_attr_i64(&w, fid, "last_step", s->step);
    for (int k = 0; k < TB_NSERIES; k++) {
        write_series(&w, fid, o, s, k);
        if (k == 0 && !w.rc) tb_fault_point("segment-write");
    }
    tb_h5w_close(&w, &fid);
    tb_h5_quiet_end(&q);
    return w.rc;
}

/* Writes the segment (o->seg_first, s->step] and fills in its record. */
static int write_segment(const tb_output *o, const tb_sim *s, tb_segment *rec, tb_error *err)
{
    memset(rec, 0, sizeof *rec);
    if (!tb_segment_name(rec->name, o->seg_first, s->step))
        return tb_fail(err, TB_EINVAL, "cannot name the output segment of steps %lld..%lld (at most "
                       "%lld)", (long long)o->seg_first, (long long)s->step, TB_SEGMENT_STEP_MAX);
    rec->first_step = o->seg_first;
    rec->last_step = s->step;
    char tmp[TB_PATH_MAX + 128], final[TB_PATH_MAX + 128], why[TB_SEG_WHY];
    snprintf(tmp, sizeof tmp, "%s/.%s.tmp", o->outdir, rec->name);
    snprintf(final, sizeof final, "%s/%s", o->outdir, rec->name);
    if (tb_h5zstd_register() < 0)
        return tb_fail(err, TB_EIO, "cannot write segment %s: the zstd HDF5 filter did not register", final);
    int rc = write_segment_file(o, s, tmp, o->seg_first, err);
    /* the checksum of what is on disk, read back */
    if (!rc && tb_segment_inspect(tmp, rec->first_step, rec->last_step, rec->checksum, NULL, why,
                                  sizeof why))
        rc = tb_fail(err, TB_EIO, "cannot write segment %s: it does not read back: %s", tmp, why);
    if (!rc && tb_fsync_path(tmp, O_RDONLY) != 0)
        rc = tb_fail(err, TB_EIO, "cannot write segment %s: fsync: %s", tmp, strerror(errno));
    if (!rc) tb_fault_point("segment-rename");
    if (!rc && rename(tmp, final) != 0)
        rc = tb_fail(err, TB_EIO, "cannot write segment %s: rename from %s: %s", final, tmp,
                     strerror(errno));
    if (rc) {
        unlink(tmp);
        return rc;
    }
    tb_fault_point("segment-dirsync");
    if (tb_fsync_path(o->outdir, O_RDONLY | O_DIRECTORY) != 0)
        return tb_fail(err, TB_EIO, "segment %s written but folder %s not synced: %s", final, o->outdir,
                       strerror(errno));
    return TB_OK;
}

int tb_output_checkpoint(tb_output *o, tb_sim *s, char *ck, size_t cklen, tb_error *err)
{
    int added = 0, rc;
    if (tb_output_pending(o) > 0) {
        tb_segment rec;
        if ((rc = write_segment(o, s, &rec, err))) return rc;
        if ((rc = tb_segment_append(s, &rec, err))) return rc;
        added = 1;
    }
    rc = tb_checkpoint_write(s, o->rundir, ck, cklen, err);
    if (rc) {
        if (added) s->nsegments--;   /* not recorded: the next advance rewrites it */
        return rc;
    }
    for (int k = 0; k < TB_NSERIES; k++) o->series[k].t = 0;
    o->seg_first = s->step + 1;
    rc = tb_run_index_write(s, o->outdir, 0, err);
    if (rc) {
        char msg[sizeof err->msg];
        snprintf(msg, sizeof msg, "%s", err->msg);
        tb_fail(err, rc, "%.1900s (the checkpoint is written; the next advance rebuilds run.h5)", msg);
    }
    return rc;
}

/* ------------------------------------------------------------- opening */

typedef struct found {
    char name[64];
    int64_t first, last;
    int recorded;
} found;

static int cmp_found(const void *a, const void *b)
{
    const found *x = a, *y = b;
    return (x->first > y->first) - (x->first < y->first);
}

/* Lists output/: removes our temporary files, returns the segment files. */
static int scan_outdir(const tb_output *o, found **list, int64_t *count, tb_error *err)
{
    *list = NULL;
    *count = 0;
    DIR *d = opendir(o->outdir);
    if (!d) return tb_fail(err, TB_EIO, "cannot list %s: %s", o->outdir, strerror(errno));
    int64_t n = 0, cap = 0;
    found *v = NULL;
    struct dirent *e;
    int rc = TB_OK;
    while ((e = readdir(d))) {
        const char *nm = e->d_name;
        size_t len = strlen(nm);
        int64_t a, b;
        int tmp_seg = len == TB_SEGMENT_NAME_LEN + 5 && nm[0] == '.' && !strcmp(nm + len - 4, ".tmp");
        if (tmp_seg) {
            char inner[64];
            memcpy(inner, nm + 1, TB_SEGMENT_NAME_LEN);
            inner[TB_SEGMENT_NAME_LEN] = '\0';
            tmp_seg = tb_segment_parse_name(inner, &a, &b);
        }
        if (tmp_seg || !strcmp(nm, ".run.h5.tmp") || !strcmp(nm, ".frames.h5md.tmp") ||
            !strcmp(nm, ".frames.xmf.tmp")) {
            char p[TB_PATH_MAX + 300];
            snprintf(p, sizeof p, "%s/%s", o->outdir, nm);
            if (unlink(p) != 0 && errno != ENOENT)
                fprintf(stderr, "tumbler: warning: cannot remove stale temporary file %s: %s\n", p,
                        strerror(errno));
            continue;
        }
        /* a name too long for the index is not one this engine wrote */
        if (!tb_segment_parse_name(nm, &a, &b) || len >= sizeof v[0].name) continue;
        if (n == cap) {
            int64_t nc = cap ? 2 * cap : 64;
            found *nv = realloc(v, (size_t)nc * sizeof *nv);
            if (!nv) { rc = tb_fail(err, TB_ENOMEM, "out of memory listing %s", o->outdir); break; }
            v = nv;
            cap = nc;
        }
        memset(&v[n], 0, sizeof v[n]);
        memcpy(v[n].name, nm, len + 1);
        v[n].first = a;
        v[n].last = b;
        n++;
    }
    closedir(d);
    if (rc) { free(v); return rc; }
    if (n > 1) qsort(v, (size_t)n, sizeof *v, cmp_found);
    *list = v;
    *count = n;
    return TB_OK;
}

static int64_t find_record(const tb_sim *s, const char *name)
{
    for (int64_t k = 0; k < s->nsegments; k++)
        if (!strcmp(s->segments[k].name, name)) return k;
    return -1;
}

/* What is wrong with recorded segment k: 0 (nothing), or a description.
 * A record of the v1 checksum (written before it covered attributes) that
 * still matches is brought to v2, so that from the next checkpoint on its
 * attributes are covered too (docs/output.md). */
static int check_record(const tb_output *o, tb_segment *g, char *what, size_t len)
{
    char path[TB_PATH_MAX + 128], hex[33], why[TB_SEG_WHY];
    snprintf(path, sizeof path, "%s/%s", o->outdir, g->name);
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(what, len, "output segment %s (steps %lld..%lld) is missing", path,
                 (long long)g->first_step, (long long)g->last_step);
        return 1;
    }
    int match;
    if (tb_segment_verify(path, g->first_step, g->last_step, g->checksum, hex, &match, NULL, why,
                          sizeof why)) {
        snprintf(what, len, "output segment %s (steps %lld..%lld) has changed: it is unreadable (%s)",
                 path, (long long)g->first_step, (long long)g->last_step, why);
        return 1;
    }
    if (match == 1) memcpy(g->checksum, hex, sizeof g->checksum);
    if (!match) {
        snprintf(what, len, "output segment %s (steps %lld..%lld) has changed: content checksum %s, "
                 "recorded %s", path, (long long)g->first_step, (long long)g->last_step, hex,
                 g->checksum);
        return 1;
    }
    return 0;
}

static int ranges_overlap(const tb_segment *list, int64_t n, int64_t a, int64_t b)
{
    for (int64_t k = 0; k < n; k++)
        if (a <= list[k].last_step && list[k].first_step <= b) return 1;
    return 0;
}

static int cmp_segment(const void *a, const void *b)
{
    const tb_segment *x = a, *y = b;
    return (x->first_step > y->first_step) - (x->first_step < y->first_step);
}

/* --rebuild-output: the records from the valid segment files present. The
 * recorded ones first (re-checksummed), then files no checkpoint recorded
 * that overlap none of them. Every loss is a warning naming its steps. */
static int rebuild_records(const tb_output *o, tb_sim *s, found *files, int64_t nfiles, int *changed,
                           tb_error *err)
{
    *changed = 0;
    tb_segment *keep = calloc((size_t)(s->nsegments + nfiles + 1), sizeof *keep);
    if (!keep) return tb_fail(err, TB_ENOMEM, "out of memory rebuilding the output records");
    int64_t nk = 0;
    char why[TB_SEG_WHY], path[TB_PATH_MAX + 128];
    tb_segment_probe probe;
    for (int64_t k = 0; k < s->nsegments; k++) {
        const tb_segment *g = &s->segments[k];
        snprintf(path, sizeof path, "%s/%s", o->outdir, g->name);
        tb_segment rec = *g;
        struct stat st;
        if (stat(path, &st) != 0) {
            fprintf(stderr, "tumbler: warning: --rebuild-output: the output has a gap at steps "
                    "%lld..%lld: segment %s is missing\n", (long long)g->first_step,
                    (long long)g->last_step, path);
            *changed = 1;
            continue;
        }
        int match;
        if (tb_segment_verify(path, g->first_step, g->last_step, g->checksum, rec.checksum, &match,
                              &probe, why, sizeof why)) {
            fprintf(stderr, "tumbler: warning: --rebuild-output: the output has a gap at steps "
                    "%lld..%lld: segment %s is not a valid segment (%s); it is no longer recorded\n",
                    (long long)g->first_step, (long long)g->last_step, path, why);
            *changed = 1;
            continue;
        }
        if (!match) {
            fprintf(stderr, "tumbler: warning: --rebuild-output: segment %s changed since it was "
                    "recorded (checksum %s, recorded %s); recorded again as it is now\n", path,
                    rec.checksum, g->checksum);
            *changed = 1;
        }
        keep[nk++] = rec;
    }
    for (int64_t f = 0; f < nfiles; f++) {
        found *x = &files[f];
        if (x->recorded || x->last > s->step || ranges_overlap(keep, nk, x->first, x->last)) continue;
        snprintf(path, sizeof path, "%s/%s", o->outdir, x->name);
        tb_segment rec;
        memset(&rec, 0, sizeof rec);
        snprintf(rec.name, sizeof rec.name, "%s", x->name);
        rec.first_step = x->first;
        rec.last_step = x->last;
        if (x->first < 1 ||
            tb_segment_inspect(path, x->first, x->last, rec.checksum, &probe, why, sizeof why)) {
            fprintf(stderr, "tumbler: warning: --rebuild-output: ignoring %s, which no checkpoint "
                    "recorded and is not a valid segment (%s)\n", path, x->first < 1 ? "step 0" : why);
            continue;
        }
        fprintf(stderr, "tumbler: warning: --rebuild-output: recording %s (steps %lld..%lld), which "
                "no checkpoint recorded\n", path, (long long)x->first, (long long)x->last);
        keep[nk++] = rec;
        *changed = 1;
    }
    if (nk > 1) qsort(keep, (size_t)nk, sizeof *keep, cmp_segment);
    char reason[TB_SEG_WHY];
    if (tb_segments_validate(keep, nk, s->step, reason, sizeof reason)) {
        free(keep);
        return tb_fail(err, TB_EINVAL, "--rebuild-output: the rebuilt records are inconsistent: %s",
                       reason);
    }
    free(s->segments);
    s->segments = keep;
    s->nsegments = nk;
    s->segcap = s->nsegments + nfiles + 1;
    return TB_OK;
}

/* Continuity: the recorded segments against the files in output/. */
static int check_continuity(tb_output *o, tb_sim *s, int rebuild, tb_error *err)
{
    found *files;
    int64_t nfiles;
    int rc = scan_outdir(o, &files, &nfiles, err);
    if (rc) return rc;
    for (int64_t f = 0; f < nfiles; f++) {
        found *x = &files[f];
        x->recorded = find_record(s, x->name) >= 0;
        if (x->recorded || x->last <= s->step) continue;
        /* ends after the checkpoint: written by an invocation that died
         * before recording it; this advance writes it again */
        char p[TB_PATH_MAX + 128];
        snprintf(p, sizeof p, "%s/%s", o->outdir, x->name);
        if (unlink(p) != 0 && errno != ENOENT)
            fprintf(stderr, "tumbler: warning: cannot remove unrecorded segment %s: %s\n", p,
                    strerror(errno));
    }
    char what[TB_SEG_WHY + 2 * TB_PATH_MAX];
    int64_t bad = 0;
    for (int64_t k = 0; k < s->nsegments; k++) {
        char w[sizeof what];
        if (check_record(o, &s->segments[k], w, sizeof w) && bad++ == 0)
            snprintf(what, sizeof what, "%s", w);
    }
    if (bad && !rebuild) {
        free(files);
        char more[96] = "";
        if (bad > 1) snprintf(more, sizeof more, " (and %lld more segment(s))", (long long)(bad - 1));
        return tb_fail(err, TB_EINVAL, "%s%s; it is recorded in the checkpoint at step %lld. "
                       "Restore it, or advance with --rebuild-output to continue without it",
                       what, more, (long long)s->step);
    }
    if (rebuild) {
        int changed = 0;
        rc = rebuild_records(o, s, files, nfiles, &changed, err);
        if (!rc && changed) {
            char ck[TB_PATH_MAX + 64];
            rc = tb_checkpoint_write(s, o->rundir, ck, sizeof ck, err);
            if (!rc)
                fprintf(stderr, "tumbler: --rebuild-output: %lld segment(s) recorded; rewrote %s with "
                        "the new records\n", (long long)s->nsegments, ck);
        }
    }
    free(files);
    return rc;
}

int tb_output_open(tb_output **out, tb_sim *s, const char *rundir, int rebuild, tb_error *err)
{
    *out = NULL;
    tb_output *o = calloc(1, sizeof *o);
    if (!o) return tb_fail(err, TB_ENOMEM, "out of memory for the run output");
    int w1 = snprintf(o->rundir, sizeof o->rundir, "%s", rundir);
    int w2 = snprintf(o->outdir, sizeof o->outdir, "%s/output", rundir);
    if (w1 < 0 || w2 < 0 || (size_t)w1 >= sizeof o->rundir || (size_t)w2 >= sizeof o->outdir) {
        free(o);
        return tb_fail(err, TB_EINVAL, "run folder path too long: %s", rundir);
    }
    o->spec = s->scene.output;
    o->turns = s->scene.omega > 0.0;
    if (!o->turns) {   /* no revolutions: only the step schedules */
        o->spec.profile_every = o->spec.frame_every = o->spec.frame_dense_every = 0;
    }
    int rc = TB_OK;
    int profiles = o->spec.profile_every > 0 || o->spec.profile_every_steps > 0;
    if (profiles && !(o->spec.slice_width > 0.0 && isfinite(o->spec.slice_width)))
        rc = tb_fail(err, TB_EINVAL, "%s: [output] slice_width must be > 0, got %g", s->scene.path,
                     o->spec.slice_width);
    o->slice_width = o->spec.slice_width;
    o->nslices = profiles && !rc ? tb_profile_nslices(s->scene.length, o->slice_width) : 1;

    /* the rows of each series */
    size_t frame_row = (size_t)s->n * 3 * sizeof(float);
    for (int k = 0; k < TB_NSERIES; k++)
        o->series[k].row = tb_series[k].is_frame ? frame_row
                         : k == TB_SERIES_AXIAL_VOLUME
                             ? (size_t)s->scene.nspecies * (size_t)o->nslices * sizeof(double)
                             : 8;
    o->profile = calloc((size_t)s->scene.nspecies * (size_t)o->nslices + 1, sizeof *o->profile);
    o->frame = calloc((size_t)s->n * 3 + 1, sizeof *o->frame);
    if (!rc && (!o->profile || !o->frame)) rc = tb_fail(err, TB_ENOMEM, "out of memory for the run output");

    if (!rc && mkdir(o->outdir, 0777) != 0 && errno != EEXIST)
        rc = tb_fail(err, TB_EIO, "cannot create %s: %s", o->outdir, strerror(errno));
    struct stat st;
    if (!rc && (stat(o->outdir, &st) != 0 || !S_ISDIR(st.st_mode)))
        rc = tb_fail(err, TB_EIO, "%s is not a folder", o->outdir);
    if (!rc) rc = check_continuity(o, s, rebuild, err);
    if (!rc && !s->sample_ref.valid) {   /* a run's first advance: from its step-0 state */
        take_reference(s, tb_energy_total(tb_energy_compute(s)));
    }
    if (!rc) rc = tb_run_index_write(s, o->outdir, 0, err);
    if (rc) {
        tb_output_free(o);
        return rc;
    }
    o->seg_first = s->step + 1;
    o->next = next_due(o, s, s->step);
    *out = o;
    return TB_OK;
}

void tb_output_free(tb_output *o)
{
    if (!o) return;
    for (int k = 0; k < TB_NSERIES; k++) {
        free(o->series[k].step);
        free(o->series[k].time);
        free(o->series[k].value);
    }
    free(o->profile);
    free(o->frame);
    free(o);
}
