/* Checkpoints (docs/checkpoint.md): one HDF5 file per checkpoint,
 * RUNDIR/checkpoints/ckpt-<step, 12 digits>.h5, holding everything that
 * decides the future of the run and the state hash over it.
 *
 * Writing: a temporary file in the same folder, every object created without
 * timestamps (the same state gives the same bytes), flushed, closed, fsync'd,
 * renamed over the final name, the folder fsync'd; then the older checkpoints
 * beyond the newest TB_CKPT_KEEP are removed. A failure removes the
 * temporary file and touches no existing checkpoint.
 *
 * Reading: newest first; a checkpoint that fails any check (format, scene
 * physics, sizes, checksums, ids, species, finiteness, state hash) is
 * skipped with a warning naming it and the reason, and an older good one is
 * used; the run never continues from a bad one. */
#include "checkpoint.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ckpt_output.h"
#include "fault.h"
#include "h5image.h"
#include "h5util.h"
#include "h5zstd.h"
#include "pairlist.h"
#include "state_fields.h"
#include "state_hash.h"

#ifndef TB_VERSION
#define TB_VERSION "unknown"
#endif
#ifndef TB_BUILD_FLAGS
#define TB_BUILD_FLAGS "unknown"
#endif

#define TB_CKPT_KEEP 3              /* retention: the newest 3 by step */
#define TB_CKPT_CHUNK_ROWS 65536    /* rows per chunk (fewer if the table is shorter) */
#define TB_CKPT_ZSTD_LEVEL 3
#define TB_CKPT_WHY 640             /* room for the reason one checkpoint was refused */

const char *tb_build_string(void)
{
    return "tumbler " TB_VERSION " gcc " __VERSION__ " flags " TB_BUILD_FLAGS;
}

/* ---------------------------------------------------------------- HDF5 glue */

/* The HDF5 error stack is silenced while we work and turned into our
 * messages (h5util.h). */
static void h5_close(hid_t *id, herr_t (*closer)(hid_t))
{
    if (*id >= 0) closer(*id);
    *id = -1;
}

/* HDF5's types for the state table's element types (state_fields.h):
 * little-endian in the file, native in memory. */
static hid_t file_type(tb_sf_type t)
{
    switch (t) {
    case TB_SF_I32: return H5T_STD_I32LE;
    case TB_SF_I64: return H5T_STD_I64LE;
    case TB_SF_U64: return H5T_STD_U64LE;
    case TB_SF_F64: break;
    }
    return H5T_IEEE_F64LE;
}

static hid_t mem_type(tb_sf_type t)
{
    switch (t) {
    case TB_SF_I32: return H5T_NATIVE_INT32;
    case TB_SF_I64: return H5T_NATIVE_INT64;
    case TB_SF_U64: return H5T_NATIVE_UINT64;
    case TB_SF_F64: break;
    }
    return H5T_NATIVE_DOUBLE;
}

/* Whether path lies in group g ("/walls/wall_u" in "/walls"). */
static int in_group(const char *path, const char *g)
{
    size_t n = strlen(g);
    return strncmp(path, g, n) == 0 && path[n] == '/' && !strchr(path + n + 1, '/');
}

/* --------------------------------------------------------------- file names */

/* Parses "ckpt-<digits>.h5" strictly: at least 12 digits, exactly what
 * "%012lld" prints for the step (no extra leading zeros, no sign). */
static int parse_ckpt_name(const char *name, long long *step)
{
    const char *p = name;
    if (strncmp(p, "ckpt-", 5) != 0) return 0;
    p += 5;
    const char *d = p;
    while (*p >= '0' && *p <= '9') p++;
    size_t nd = (size_t)(p - d);
    if (nd < 12 || nd > 18 || strcmp(p, ".h5") != 0) return 0;
    long long v = 0;
    for (const char *q = d; q < p; q++) v = v * 10 + (*q - '0');
    char canon[64];
    snprintf(canon, sizeof canon, "ckpt-%012lld.h5", v);
    if (strcmp(canon, name) != 0) return 0;
    *step = v;
    return 1;
}

/* ".ckpt-<digits>.h5.tmp", left only by a writer that died */
static int is_stale_tmp(const char *name)
{
    if (strncmp(name, ".ckpt-", 6) != 0) return 0;
    const char *p = name + 6;
    const char *d = p;
    while (*p >= '0' && *p <= '9') p++;
    return p - d >= 12 && strcmp(p, ".h5.tmp") == 0;
}

static int cmp_step_desc(const void *a, const void *b)
{
    long long x = *(const long long *)a, y = *(const long long *)b;
    return (x < y) - (x > y);
}

/* The steps of the checkpoints in dir, newest first. *steps is malloc'd
 * (NULL when none). Returns the count, or -1 with errno set. */
static long list_checkpoints(const char *dir, long long **steps)
{
    *steps = NULL;
    DIR *dp = opendir(dir);
    if (!dp) return -1;
    long n = 0, cap = 0;
    long long *v = NULL;
    struct dirent *e;
    while ((e = readdir(dp))) {
        long long st;
        if (!parse_ckpt_name(e->d_name, &st)) continue;
        if (n == cap) {
            long nc = cap ? 2 * cap : 16;
            long long *nv = realloc(v, (size_t)nc * sizeof *nv);
            if (!nv) {
                free(v);
                closedir(dp);
                errno = ENOMEM;
                return -1;
            }
            v = nv;
            cap = nc;
        }
        v[n++] = st;
    }
    closedir(dp);
    if (n) qsort(v, (size_t)n, sizeof *v, cmp_step_desc);
    *steps = v;
    return n;
}

static int ckpt_path(char *out, size_t len, const char *dir, long long step)
{
    int w = snprintf(out, len, "%s/ckpt-%012lld.h5", dir, step);
    return w > 0 && (size_t)w < len;
}

/* ------------------------------------------------------------------ writing */

typedef struct wctx {
    const char *path;   /* the temporary file, for messages */
    tb_error *err;
} wctx;

static int wfail(const wctx *w, const char *what)
{
    char h5[512];
    tb_h5_error(h5, sizeof h5);
    return tb_fail(w->err, TB_EIO, "cannot write checkpoint %s: %s: %s", w->path, what, h5);
}

static hid_t create_group(const wctx *w, hid_t fid, const char *name, int *rc)
{
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    hid_t g = -1;
    if (gcpl >= 0 && H5Pset_obj_track_times(gcpl, 0) >= 0)
        g = H5Gcreate2(fid, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    if (g < 0) *rc = wfail(w, name);
    if (gcpl >= 0) H5Pclose(gcpl);
    return g;
}

/* A rows x cols table (cols == 0: a vector of rows), chunked by
 * min(rows, TB_CKPT_CHUNK_ROWS) rows, filters Fletcher32, shuffle, zstd in
 * that order. An empty table (rows == 0) is written too: HDF5 chunks must be
 * at least 1 long, so its row dimension is declared extendible. */
static int write_table(const wctx *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype,
                       int64_t rows, int cols, const void *data)
{
    int rank = cols ? 2 : 1;
    hsize_t dims[2] = {(hsize_t)rows, (hsize_t)cols};
    hsize_t maxdims[2] = {rows ? (hsize_t)rows : H5S_UNLIMITED, (hsize_t)cols};
    hsize_t chunk[2] = {rows ? (hsize_t)(rows < TB_CKPT_CHUNK_ROWS ? rows : TB_CKPT_CHUNK_ROWS) : 1,
                        (hsize_t)cols};
    const unsigned level = TB_CKPT_ZSTD_LEVEL;
    int rc = TB_OK;
    hid_t space = -1, dcpl = -1, dset = -1;

    space = H5Screate_simple(rank, dims, maxdims);
    if (space < 0) { rc = wfail(w, name); goto done; }
    dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (dcpl < 0 || H5Pset_obj_track_times(dcpl, 0) < 0 || H5Pset_chunk(dcpl, rank, chunk) < 0 ||
        H5Pset_fletcher32(dcpl) < 0 || H5Pset_shuffle(dcpl) < 0 ||
        H5Pset_filter(dcpl, TB_H5Z_FILTER_ZSTD, H5Z_FLAG_OPTIONAL, 1, &level) < 0) {
        rc = wfail(w, name);
        goto done;
    }
    dset = H5Dcreate2(loc, name, ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (dset < 0) { rc = wfail(w, name); goto done; }
    if (rows > 0 && H5Dwrite(dset, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
        rc = wfail(w, name);
        goto done;
    }
done:
    h5_close(&dset, H5Dclose);
    h5_close(&dcpl, H5Pclose);
    h5_close(&space, H5Sclose);
    return rc;
}

static int write_attr(const wctx *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype,
                      hsize_t count, const void *data)
{
    hid_t space = count == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, NULL);
    hid_t a = space >= 0 ? H5Acreate2(loc, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT) : -1;
    int rc = TB_OK;
    if (a < 0 || H5Awrite(a, mtype, data) < 0) rc = wfail(w, name);
    h5_close(&a, H5Aclose);
    h5_close(&space, H5Sclose);
    return rc;
}

/* fixed-length, NUL-terminated strings: `count` of them, `size` bytes each
 * (count 0: one scalar string) */
static int write_attr_str(const wctx *w, hid_t loc, const char *name, const char *data,
                          size_t size, hsize_t count)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    int rc = TB_OK;
    if (t < 0 || H5Tset_size(t, size) < 0 || H5Tset_strpad(t, H5T_STR_NULLTERM) < 0)
        rc = wfail(w, name);
    else
        rc = write_attr(w, loc, name, t, t, count, data);
    h5_close(&t, H5Tclose);
    return rc;
}

/* The root attributes: the format version, the state table's scalars and
 * derived values in its order, its count, its scene hash, then the state
 * hash and what describes the build and the species. (By kind, not in the
 * table's order: the order of the header's messages that checkpoints had
 * before the table, so the same state still gives the same bytes.) */
static int write_root_attrs(const wctx *w, hid_t fid, const tb_sim *s)
{
    const tb_scene *sc = &s->scene;
    int version = TB_CHECKPOINT_FORMAT;
    int rc = write_attr(w, fid, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &version);
    static const tb_sf_kind order[] = {TB_SF_SCALAR, TB_SF_COUNT, TB_SF_SCENE};
    for (size_t o = 0; o < sizeof order / sizeof *order; o++)
        for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
            const tb_state_field *f = &tb_state_fields[k];
            int kind = f->kind == TB_SF_DERIVED ? TB_SF_SCALAR : (int)f->kind;
            if (kind != (int)order[o]) continue;
            if (f->kind == TB_SF_DERIVED) {
                double v = f->derive(s);
                rc = write_attr(w, fid, f->path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, &v);
            } else if (f->kind == TB_SF_SCENE) {
                char scene_hash[33];
                tb_scene_physics_hash(sc, scene_hash);
                rc = write_attr_str(w, fid, f->path, scene_hash, 33, 0);
            } else {
                rc = write_attr(w, fid, f->path, file_type(f->type), mem_type(f->type),
                                (hsize_t)f->count, tb_sf_data(s, f));
            }
        }
    if (rc) return rc;

    char state_hash[33];
    tb_state_hash(s, state_hash);
    const char *build = tb_build_string();
    if ((rc = write_attr_str(w, fid, "state_hash", state_hash, 33, 0)) ||
        (rc = write_attr_str(w, fid, "build", build, strlen(build) + 1, 0)))
        return rc;

    /* species_names: one fixed-length string per species, in scene order
     * (the species codes of /particles/species index it) */
    int ns = sc->nspecies > 0 && sc->nspecies <= TB_MAX_SPECIES ? sc->nspecies : 0;
    if (ns == 0) return write_attr_str(w, fid, "species_names", "", 1, 0);
    char names[TB_MAX_SPECIES][TB_NAME_MAX];
    memset(names, 0, sizeof names);
    for (int c = 0; c < ns; c++) {
        memcpy(names[c], sc->species[c].name, TB_NAME_MAX);
        names[c][TB_NAME_MAX - 1] = '\0';
    }
    return write_attr_str(w, fid, "species_names", &names[0][0], TB_NAME_MAX, (hsize_t)ns);
}

/* A TB_SF_PAIRS row into group g: the kept entries of s->pairs in
 * pair-list order, as (id_i, id_j) and u. */
static int write_pairs(const wctx *w, hid_t g, const tb_sim *s, const tb_state_field *f)
{
    const tb_pairlist *pl = &s->pairs;
    int64_t m = 0;
    if (pl->u)
        for (int64_t k = 0; k < pl->n; k++) m += tb_state_pair_kept(&pl->u[k]);
    int32_t *ids = malloc((size_t)(m ? m : 1) * 2 * sizeof *ids);
    tb_vec3 *u = malloc((size_t)(m ? m : 1) * sizeof *u);
    int rc = TB_OK;
    if (!ids || !u) {
        rc = tb_fail(w->err, TB_ENOMEM, "cannot write checkpoint %s: out of memory for %lld contacts",
                     w->path, (long long)m);
        goto done;
    }
    int64_t r = 0;
    if (pl->u)
        for (int64_t k = 0; k < pl->n; k++) {
            if (!tb_state_pair_kept(&pl->u[k])) continue;
            ids[2 * r] = s->id[pl->i[k]];
            ids[2 * r + 1] = s->id[pl->j[k]];
            u[r++] = pl->u[k];
        }
    if (!(rc = write_table(w, g, tb_sf_basename(f->path), H5T_STD_I32LE, H5T_NATIVE_INT32, m, 2,
                           ids)))
        rc = write_table(w, g, tb_sf_basename(f->path2), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, m, 3, u);
done:
    free(ids);
    free(u);
    return rc;
}

/* Reads the closed image back through the reader (every check it makes)
 * and compares its state hash with s's: what goes to disk is a checkpoint
 * the next run will accept, and the state it holds is s. */
static int read_back(const tb_sim *s, const tb_h5image *img, const char *path, tb_error *err)
{
    size_t size;
    const void *bytes = tb_h5image_bytes(img, &size);
    tb_sim back;
    tb_error rerr = {{0}};
    int rc = tb_checkpoint_read_image(&back, bytes, size, path, &s->scene, &rerr);
    if (rc) {
        tb_sim_free(&back);
        return tb_fail(err, TB_EIO, "cannot write checkpoint %s: it does not read back: %s", path,
                       rerr.msg);
    }
    char want[33], got[33];
    tb_state_hash(s, want);
    tb_state_hash(&back, got);
    tb_sim_free(&back);
    if (strcmp(want, got) != 0)
        return tb_fail(err, TB_EIO, "cannot write checkpoint %s: it reads back as state hash %s, "
                       "the state's is %s", path, got, want);
    return TB_OK;
}

static int write_file(const tb_sim *s, const char *path, tb_error *err)
{
    wctx w = {path, err};
    int rc = TB_OK;
    hid_t fid = -1, g = -1;
    tb_h5image img = {NULL};

    /* the pinned format (h5util.h): every object header and chunk index
     * carries a checksum, so a flipped metadata byte is detected too; built
     * in memory and written out by tb_h5image_write (h5image.h), so a full
     * disk is one clear errno, not a file stuck half-open in HDF5 */
    fid = tb_h5_create_file(path, &img);
    if (fid < 0) { rc = wfail(&w, "create"); goto done; }

    /* the state table's datasets, group by group in the layout's order,
     * each group's in the table's; a group none of whose rows the state
     * has is left out */
    for (size_t gi = 0; gi < tb_state_ngroups; gi++) {
        const char *gname = tb_state_groups[gi];
        int any = 0;
        for (size_t k = 0; k < tb_state_nfields; k++)
            any |= in_group(tb_state_fields[k].path, gname) && tb_sf_present(s, &tb_state_fields[k]);
        if (!any) continue;
        g = create_group(&w, fid, gname, &rc);
        if (g < 0) goto done;
        for (size_t k = 0; k < tb_state_nfields; k++) {
            const tb_state_field *f = &tb_state_fields[k];
            if (!in_group(f->path, gname) || !tb_sf_present(s, f)) continue;
            if (f->kind == TB_SF_PAIRS)
                rc = write_pairs(&w, g, s, f);
            else
                rc = write_table(&w, g, tb_sf_basename(f->path), file_type(f->type),
                                 mem_type(f->type), s->n, f->count, tb_sf_data(s, f));
            if (rc) goto done;
        }
        h5_close(&g, H5Gclose);
    }

    /* the output records and diagnostics (ckpt_output.c; not in the state hash) */
    if ((rc = tb_ckpt_output_write(fid, s, path, err))) goto done;
    if ((rc = write_root_attrs(&w, fid, s))) goto done;

    tb_fault_point("checkpoint-write");
    rc = tb_h5image_close(fid, &img, path, "checkpoint", err);
    fid = -1;
    if (!rc) rc = read_back(s, &img, path, err);
    tb_fault_point("checkpoint-readback");
    if (!rc) rc = tb_h5image_store(&img, path, "checkpoint", err);
done:
    h5_close(&g, H5Gclose);
    tb_h5image_discard(fid, &img);
    return rc;
}

/* Retention: keep the TB_CKPT_KEEP checkpoints with the highest steps, and
 * always the one just written (even if a rewound run put it below them).
 * Failing to remove an old one is not an error: it is reported and left. */
static void prune(const char *dir, long long written)
{
    long long *steps;
    long n = list_checkpoints(dir, &steps);
    for (long k = TB_CKPT_KEEP; k < n; k++) {
        if (steps[k] == written) continue;
        char p[TB_PATH_MAX + 64];
        if (!ckpt_path(p, sizeof p, dir, steps[k])) continue;
        if (unlink(p) != 0 && errno != ENOENT)
            fprintf(stderr, "tumbler: warning: cannot remove old checkpoint %s: %s\n", p,
                    strerror(errno));
    }
    free(steps);

    /* temporary files of writers that died (only one invocation writes a
     * run at a time, and ours has been renamed by now) */
    DIR *dp = opendir(dir);
    if (!dp) return;
    struct dirent *e;
    while ((e = readdir(dp))) {
        if (!is_stale_tmp(e->d_name)) continue;
        char p[TB_PATH_MAX + 300];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    closedir(dp);
}

int tb_checkpoint_write(const tb_sim *s, const char *rundir, char *path_out, size_t path_len,
                        tb_error *err)
{
    char dir[TB_PATH_MAX], tmp[TB_PATH_MAX + 64], final[TB_PATH_MAX + 64];
    long long step = (long long)s->step;
    if (step < 0)
        return tb_fail(err, TB_EINVAL, "cannot write a checkpoint at negative step %lld", step);
    int wd = snprintf(dir, sizeof dir, "%s/checkpoints", rundir);
    if (wd < 0 || (size_t)wd >= sizeof dir)
        return tb_fail(err, TB_EINVAL, "run folder path too long: %s", rundir);
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return tb_fail(err, TB_EIO, "cannot create %s: %s", dir, strerror(errno));
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return tb_fail(err, TB_EIO, "%s is not a folder", dir);
    snprintf(tmp, sizeof tmp, "%s/.ckpt-%012lld.h5.tmp", dir, step);
    ckpt_path(final, sizeof final, dir, step);

    if (tb_h5zstd_register() < 0)
        return tb_fail(err, TB_EIO, "cannot write checkpoint %s: the zstd HDF5 filter did not register",
                       final);

    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    int rc = write_file(s, tmp, err);
    tb_h5_quiet_end(&q);
    if (rc) {
        unlink(tmp);
        return rc;
    }
    tb_fault_point("checkpoint-rename");
    if (rename(tmp, final) != 0) {
        rc = tb_fail(err, TB_EIO, "cannot write checkpoint %s: rename from %s: %s", final, tmp,
                     strerror(errno));
        unlink(tmp);
        return rc;
    }
    /* the rename is durable only once the folder is on disk; the new file
     * is complete either way, so it stays */
    tb_fault_point("checkpoint-dirsync");
    if (tb_fsync_path(dir, O_RDONLY | O_DIRECTORY) != 0)
        return tb_fail(err, TB_EIO, "checkpoint %s written but folder %s not synced: %s", final, dir,
                       strerror(errno));

    prune(dir, step);
    if (path_out && path_len) snprintf(path_out, path_len, "%s", final);
    return TB_OK;
}

/* ------------------------------------------------------------------ reading */

/* One checkpoint being read: the file, and the reason it was refused. */
typedef struct rctx {
    const char *path;
    hid_t fid;
    char *why;
    size_t whylen;
    tb_scene scene;       /* the scene as the run has it (dt = auto resolved) */
    long long name_step;  /* the step its file name gives; -1: no name to match */
    uint64_t file_size;   /* bytes: every count read from the file is bounded by it */
} rctx;

static int refuse(rctx *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int refuse(rctx *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->why, r->whylen, fmt, ap);
    va_end(ap);
    return TB_EINVAL;
}

static int refuse_h5(rctx *r, const char *what)
{
    char h5[400];
    tb_h5_error(h5, sizeof h5);
    return refuse(r, "%s: %s", what, h5);
}

/* Opens attribute `name` of the root and checks that it holds `count`
 * values of type class `cls` (count 0: a scalar or one value). */
static hid_t open_attr(rctx *r, const char *name, H5T_class_t cls, hssize_t count, int *rc)
{
    hid_t a = -1, t = -1, sp = -1;
    htri_t ex = H5Aexists(r->fid, name);
    if (ex < 0) { *rc = refuse_h5(r, name); return -1; }
    if (ex == 0) { *rc = refuse(r, "no %s attribute", name); return -1; }
    a = H5Aopen(r->fid, name, H5P_DEFAULT);
    if (a < 0) { *rc = refuse_h5(r, name); return -1; }
    t = H5Aget_type(a);
    sp = H5Aget_space(a);
    hssize_t np = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    H5T_class_t c = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
    if (t < 0 || sp < 0 || np < 0) {
        *rc = refuse_h5(r, name);
    } else if (c != cls || np != (count ? count : 1)) {
        *rc = refuse(r, "attribute %s has the wrong type or size", name);
    } else {
        *rc = TB_OK;
    }
    h5_close(&t, H5Tclose);
    h5_close(&sp, H5Sclose);
    if (*rc) h5_close(&a, H5Aclose);
    return a;
}

static int read_attr(rctx *r, const char *name, H5T_class_t cls, hid_t mtype, hssize_t count,
                     void *out)
{
    int rc;
    hid_t a = open_attr(r, name, cls, count, &rc);
    if (a < 0) return rc;
    if (H5Aread(a, mtype, out) < 0) rc = refuse_h5(r, name);
    H5Aclose(a);
    return rc;
}

static int read_attr_i64(rctx *r, const char *name, int64_t *v)
{
    return read_attr(r, name, H5T_INTEGER, H5T_NATIVE_INT64, 0, v);
}

static int read_attr_f64(rctx *r, const char *name, double *v)
{
    return read_attr(r, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, 0, v);
}

/* a fixed-length string attribute into out[cap], NUL-terminated */
static int read_attr_str(rctx *r, const char *name, char *out, size_t cap)
{
    int rc;
    hid_t a = open_attr(r, name, H5T_STRING, 0, &rc);
    if (a < 0) return rc;
    hid_t t = H5Aget_type(a);
    size_t size = t >= 0 ? H5Tget_size(t) : 0;
    htri_t var = t >= 0 ? H5Tis_variable_str(t) : -1;
    if (t < 0 || var != 0 || size == 0 || size >= cap) {
        rc = refuse(r, "attribute %s is not a fixed-length string of at most %zu bytes", name, cap - 1);
    } else {
        memset(out, 0, cap);
        if (H5Aread(a, t, out) < 0) rc = refuse_h5(r, name);
        out[size] = '\0';
    }
    h5_close(&t, H5Tclose);
    H5Aclose(a);
    return rc;
}

/* A table the reader expects: its rows and columns (cols 0: a vector) and
 * its element type. */
typedef struct table {
    const char *name;   /* full path in the file */
    int cols;
    tb_sf_type type;
} table;

static H5T_class_t type_class(tb_sf_type t)
{
    return t == TB_SF_F64 ? H5T_FLOAT : H5T_INTEGER;
}

static const char *type_name(tb_sf_type t)
{
    switch (t) {
    case TB_SF_I32: return "int32";
    case TB_SF_I64: return "int64";
    case TB_SF_U64: return "uint64";
    case TB_SF_F64: break;
    }
    return "float64";
}

/* the datasets of a state-table row: a particle table's, or the history
 * table's ids (k = 0) and u (k = 1) */
static table table_of(const tb_state_field *f, int k)
{
    if (f->kind == TB_SF_PAIRS)
        return k == 0 ? (table){f->path, 2, TB_SF_I32} : (table){f->path2, 3, TB_SF_F64};
    return (table){f->path, f->count, f->type};
}

/* A chunk is decompressed whole: its dims (from the file) may not exceed
 * the dataset's (an empty table has chunks of one row), so that reading
 * never allocates more than the dataset's own size. */
static int check_chunks(rctx *r, hid_t d, const char *name, int rank, const hsize_t *dims)
{
    hid_t dcpl = H5Dget_create_plist(d);
    if (dcpl < 0) return refuse_h5(r, name);
    int rc = TB_OK;
    if (H5Pget_layout(dcpl) == H5D_CHUNKED) {
        hsize_t chunk[2] = {0, 0};
        if (H5Pget_chunk(dcpl, 2, chunk) != rank) {
            rc = refuse(r, "dataset %s has chunks of the wrong rank", name);
        } else {
            for (int k = 0; k < rank && !rc; k++)
                if (chunk[k] == 0 || chunk[k] > (dims[k] ? dims[k] : 1))
                    rc = refuse(r, "dataset %s has chunks of %llu in a dimension of %llu", name,
                                (unsigned long long)chunk[k], (unsigned long long)dims[k]);
        }
    }
    H5Pclose(dcpl);
    return rc;
}

/* Checks that `t` exists with dims (rows[, cols]) and an element type that
 * converts to ours without loss; sets *rows_out (when rows < 0: any count,
 * reported). */
static int check_table(rctx *r, const table *t, int64_t rows, int64_t *rows_out)
{
    hid_t d = -1, sp = -1, ty = -1;
    int rc = TB_OK;
    htri_t ex = H5Lexists(r->fid, t->name, H5P_DEFAULT);
    if (ex <= 0) {
        /* a missing group shows as an error of H5Lexists on the path */
        return refuse(r, "no dataset %s", t->name);
    }
    d = H5Dopen2(r->fid, t->name, H5P_DEFAULT);
    if (d < 0) return refuse_h5(r, t->name);
    sp = H5Dget_space(d);
    ty = H5Dget_type(d);
    int rank = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    hsize_t dims[2] = {0, 0};
    if (sp < 0 || ty < 0 || rank < 0) {
        rc = refuse_h5(r, t->name);
        goto done;
    }
    if (rank != (t->cols ? 2 : 1) || H5Sget_simple_extent_dims(sp, dims, NULL) < 0) {
        rc = refuse(r, "dataset %s has rank %d, expected %d", t->name, rank, t->cols ? 2 : 1);
        goto done;
    }
    if (t->cols && dims[1] != (hsize_t)t->cols) {
        rc = refuse(r, "dataset %s has %llu columns, expected %d", t->name,
                    (unsigned long long)dims[1], t->cols);
        goto done;
    }
    if (rows >= 0 && dims[0] != (hsize_t)rows) {
        rc = refuse(r, "dataset %s has %llu rows, but n_particles is %lld", t->name,
                    (unsigned long long)dims[0], (long long)rows);
        goto done;
    }
    if (dims[0] > (hsize_t)INT32_MAX) {
        rc = refuse(r, "dataset %s has %llu rows, more than this build handles", t->name,
                    (unsigned long long)dims[0]);
        goto done;
    }
    size_t size = H5Tget_size(ty);
    int ok = H5Tget_class(ty) == type_class(t->type) && size == tb_sf_type_size(t->type) &&
             (t->type == TB_SF_F64 ||
              H5Tget_sign(ty) == (t->type == TB_SF_U64 ? H5T_SGN_NONE : H5T_SGN_2));
    if (!ok) {
        rc = refuse(r, "dataset %s has the wrong element type (expected %s)", t->name,
                    type_name(t->type));
        goto done;
    }
    if (dims[0] > r->file_size) {
        rc = refuse(r, "dataset %s claims %llu rows, more than a %llu-byte file can hold", t->name,
                    (unsigned long long)dims[0], (unsigned long long)r->file_size);
        goto done;
    }
    if ((rc = check_chunks(r, d, t->name, rank, dims))) goto done;
    if (rows_out) *rows_out = (int64_t)dims[0];
done:
    h5_close(&ty, H5Tclose);
    h5_close(&sp, H5Sclose);
    h5_close(&d, H5Dclose);
    return rc;
}

/* Reads a table already checked by check_table into buf (rows entries). A
 * checksum or decompression failure shows up here. */
static int read_table(rctx *r, const table *t, int64_t rows, void *buf)
{
    if (rows == 0) return TB_OK;
    hid_t d = H5Dopen2(r->fid, t->name, H5P_DEFAULT);
    if (d < 0) return refuse_h5(r, t->name);
    int rc = TB_OK;
    if (H5Dread(d, mem_type(t->type), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
        char h5[400];
        tb_h5_error(h5, sizeof h5);
        rc = refuse(r, "dataset %s does not read back (corrupted?): %s", t->name, h5);
    }
    H5Dclose(d);
    return rc;
}

static int finite_vec(const tb_vec3 *v, int64_t n, int64_t *bad)
{
    for (int64_t p = 0; p < n; p++)
        if (!isfinite(v[p].x) || !isfinite(v[p].y) || !isfinite(v[p].z)) {
            *bad = p;
            return 0;
        }
    return 1;
}

typedef struct hentry {
    int32_t i, j;
    tb_vec3 u;
} hentry;

static int cmp_hentry(const void *a, const void *b)
{
    const hentry *x = a, *y = b;
    if (x->i != y->i) return (x->i > y->i) - (x->i < y->i);
    return (x->j > y->j) - (x->j < y->j);
}

/* The optional tables must be there exactly when the scene keeps them
 * (which the scene hash already fixes). */
static int check_optional(rctx *r, const table *t, int want, int64_t rows, int64_t *rows_out)
{
    htri_t ex = H5Lexists(r->fid, t->name, H5P_DEFAULT);
    if (ex < 0) ex = 0;  /* a missing parent group */
    if (want) return check_table(r, t, rows, rows_out);
    if (ex > 0) return refuse(r, "dataset %s is present but the scene keeps no such history", t->name);
    return TB_OK;
}

/* A TB_SF_PAIRS row of m entries (shapes checked) into s->pairs: ids to
 * indices (s->id is a permutation by now), i < j, sorted by (i, j), no pair
 * twice. */
static int read_pairs(rctx *r, tb_sim *s, const tb_state_field *f, int64_t m)
{
    int32_t *ids = malloc((size_t)(m ? m : 1) * 2 * sizeof *ids);
    tb_vec3 *u = malloc((size_t)(m ? m : 1) * sizeof *u);
    hentry *e = malloc((size_t)(m ? m : 1) * sizeof *e);
    int32_t *index_of = malloc((size_t)(s->n ? s->n : 1) * sizeof *index_of);
    int rc = TB_OK;
    if (!ids || !u || !e || !index_of) {
        rc = refuse(r, "out of memory for %lld contacts", (long long)m);
        goto done;
    }
    for (int64_t p = 0; p < s->n; p++) index_of[s->id[p]] = (int32_t)p;
    table tid = table_of(f, 0), tu = table_of(f, 1);
    if ((rc = read_table(r, &tid, m, ids)) || (rc = read_table(r, &tu, m, u))) goto done;
    for (int64_t k = 0; k < m; k++) {
        int32_t a = ids[2 * k], b = ids[2 * k + 1];
        if (a < 0 || a >= s->n || b < 0 || b >= s->n) {
            rc = refuse(r, "contact %lld names particle ids %d, %d, not all in 0..%lld", (long long)k,
                        a, b, (long long)s->n - 1);
            goto done;
        }
        e[k].i = index_of[a];
        e[k].j = index_of[b];
        e[k].u = u[k];
        if (e[k].i >= e[k].j) {
            rc = refuse(r, "contact %lld (ids %d, %d) is not a pair i < j", (long long)k, a, b);
            goto done;
        }
        if (!finite_vec(&e[k].u, 1, &(int64_t){0})) {
            rc = refuse(r, "contact %lld (ids %d, %d) has a non-finite u", (long long)k, a, b);
            goto done;
        }
    }
    if (m > 1) qsort(e, (size_t)m, sizeof *e, cmp_hentry);
    for (int64_t k = 1; k < m; k++)
        if (e[k].i == e[k - 1].i && e[k].j == e[k - 1].j) {
            rc = refuse(r, "contact between particles %d and %d appears twice", s->id[e[k].i],
                        s->id[e[k].j]);
            goto done;
        }
    if (tb_pairlist_reserve(&s->pairs, m, 1) != TB_OK) {
        rc = refuse(r, "out of memory for %lld contacts", (long long)m);
        goto done;
    }
    for (int64_t k = 0; k < m; k++) {
        s->pairs.i[k] = e[k].i;
        s->pairs.j[k] = e[k].j;
        s->pairs.u[k] = e[k].u;
    }
    s->pairs.n = m;
    s->pairs.istart_n = -1;   /* its per-i starts are computed at the first build */
done:
    free(ids);
    free(u);
    free(e);
    free(index_of);
    return rc;
}

/* The state table's scene row (the scene's physics must match) and its
 * count row: n, bounded by the file's size. */
static int read_scene_count(rctx *r, const tb_scene *sc, int64_t *n)
{
    int rc = TB_OK;
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind != TB_SF_SCENE) continue;
        char want_hash[33], got_hash[64];
        tb_scene_physics_hash(sc, want_hash);
        if ((rc = read_attr_str(r, f->path, got_hash, sizeof got_hash))) break;
        if (strcmp(got_hash, want_hash) != 0)
            rc = refuse(r, "the scene's physics changed since this run started (scene hash %s in "
                           "the checkpoint, %s for %s)", got_hash, want_hash, sc->path);
    }
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind != TB_SF_COUNT) continue;
        if ((rc = read_attr_i64(r, f->path, n))) break;
        if (*n < 0 || *n > INT32_MAX || (uint64_t)*n > r->file_size)
            rc = refuse(r, "%s = %lld is out of range (0..%lld for a %llu-byte file)", f->path,
                        (long long)*n, (long long)(r->file_size < INT32_MAX ? r->file_size : INT32_MAX),
                        (unsigned long long)r->file_size);
    }
    return rc;
}

/* Every particle table that every state has: n rows, before anything is
 * allocated. */
static int check_shapes(rctx *r, int64_t n)
{
    int rc = TB_OK;
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        table t = table_of(f, 0);
        if (f->kind == TB_SF_PARTICLES && !(f->flags & TB_SF_OPTIONAL)) rc = check_table(r, &t, n, NULL);
    }
    return rc;
}

/* The optional tables: exactly those the scene implies for s (just
 * created); rows[k] gets the history table's length. */
static int check_implied(rctx *r, const tb_sim *s, int64_t *rows)
{
    int rc = TB_OK;
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        int want = tb_sf_present(s, f);
        table t0 = table_of(f, 0), t1 = table_of(f, 1);
        if (f->kind == TB_SF_PAIRS) {
            if (!(rc = check_optional(r, &t0, want, -1, &rows[k])))
                rc = check_optional(r, &t1, want, want ? rows[k] : -1, NULL);
        } else if (f->kind == TB_SF_PARTICLES && (f->flags & TB_SF_OPTIONAL)) {
            rc = check_optional(r, &t0, want, s->n, NULL);
        }
    }
    return rc;
}

/* The rows' values into s, each checked by its row: the particle tables,
 * then the history (which maps ids, checked by then), then the clock, the
 * growth schedule and the generator. */
static int read_rows(rctx *r, tb_sim *s, const int64_t *rows)
{
    int rc = TB_OK;
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        table t = table_of(f, 0);
        if (f->kind == TB_SF_PARTICLES && tb_sf_present(s, f))
            rc = read_table(r, &t, s->n, tb_sf_data_mut(s, f));
    }
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind == TB_SF_PARTICLES && tb_sf_present(s, f) && f->check &&
            f->check(s, f, r->why, r->whylen))
            rc = TB_EINVAL;
    }
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind == TB_SF_PAIRS && tb_sf_present(s, f)) rc = read_pairs(r, s, f, rows[k]);
    }
    for (size_t k = 0; k < tb_state_nfields && !rc; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind != TB_SF_SCALAR) continue;
        rc = read_attr(r, f->path, type_class(f->type), mem_type(f->type), f->count,
                       tb_sf_data_mut(s, f));
        if (!rc && f->check && f->check(s, f, r->why, r->whylen)) rc = TB_EINVAL;
    }
    return rc;
}

/* The output records' table is read by ckpt_output.c: bound its length by
 * the file's size before that allocates it. */
static int check_segments_size(rctx *r)
{
    if (H5Lexists(r->fid, "/output", H5P_DEFAULT) <= 0 ||
        H5Lexists(r->fid, "/output/segments", H5P_DEFAULT) <= 0)
        return TB_OK;   /* absent or damaged: ckpt_output.c says which */
    hid_t d = H5Dopen2(r->fid, "/output/segments", H5P_DEFAULT);
    if (d < 0) return TB_OK;
    hid_t sp = H5Dget_space(d);
    hsize_t dims[1] = {0};
    int rc = TB_OK;
    if (sp >= 0 && H5Sget_simple_extent_ndims(sp) == 1 && H5Sget_simple_extent_dims(sp, dims, NULL) == 1) {
        if (dims[0] > r->file_size)
            rc = refuse(r, "dataset /output/segments claims %llu records, more than a %llu-byte "
                           "file can hold", (unsigned long long)dims[0],
                        (unsigned long long)r->file_size);
        else
            rc = check_chunks(r, d, "/output/segments", 1, dims);
    }
    h5_close(&sp, H5Sclose);
    H5Dclose(d);
    return rc;
}

/* Reads and validates the checkpoint open as r->fid into s (zeroed first).
 * On success s holds the state and build[] the build string stored in the
 * file; on failure s is freed (zeroed) and r->why says why. The file stays
 * open: the caller closes it. */
static int read_fid(tb_sim *s, rctx *r, const tb_scene *sc, char *build, size_t buildlen)
{
    int rc = TB_OK, created = 0;
    memset(s, 0, sizeof *s);
    hsize_t fsize = 0;
    if (H5Fget_filesize(r->fid, &fsize) < 0) { rc = refuse_h5(r, "file size"); goto done; }
    r->file_size = (uint64_t)fsize;

    int64_t version, n = 0;
    if ((rc = read_attr_i64(r, "format_version", &version))) goto done;
    if (version != TB_CHECKPOINT_FORMAT) {
        rc = refuse(r, "format version %lld, this build reads version %d", (long long)version,
                    TB_CHECKPOINT_FORMAT);
        goto done;
    }
    /* dt = auto is resolved once, when the run starts: a later build whose
     * rule gives another value continues the run with the value it has */
    tb_scene *scx = &r->scene;
    *scx = *sc;
    if (sc->dt_auto && (rc = read_attr_f64(r, "dt", &scx->dt))) goto done;
    if (!(scx->dt > 0.0) || !isfinite(scx->dt)) {
        rc = refuse(r, "dt = %g is not a positive number", scx->dt);
        goto done;
    }
    sc = scx;

    /* the state table's rows (state_fields.c), pass by pass */
    int64_t rows[TB_STATE_NFIELDS_MAX] = {0};
    if ((rc = read_scene_count(r, sc, &n)) || (rc = check_shapes(r, n))) goto done;
    tb_error cerr;
    if (tb_sim_create(s, sc, n, &cerr) != TB_OK) {
        rc = refuse(r, "%s", cerr.msg);
        goto done;
    }
    created = 1;
    if ((rc = check_implied(r, s, rows)) || (rc = read_rows(r, s, rows))) goto done;
    for (int64_t p = 0; p < n; p++) s->dcontact[p] = s->diameter[p];  /* the integrator rescales */
    tb_sim_set_masses(s);

    char stored[64], recomputed[33];
    if ((rc = read_attr_str(r, "state_hash", stored, sizeof stored))) goto done;
    tb_state_hash(s, recomputed);
    if (strcmp(stored, recomputed) != 0) {
        rc = refuse(r, "its contents do not match its state hash (stored %s, recomputed %s)", stored,
                    recomputed);
        goto done;
    }
    /* after the state hash: a consistent file under another step's name
     * (a copy, a rename) would otherwise be taken as that step */
    if (r->name_step >= 0 && s->step != r->name_step) {
        rc = refuse(r, "it records step %lld, but its file name says step %lld (renamed or copied?)",
                    (long long)s->step, r->name_step);
        goto done;
    }
    if ((rc = read_attr_str(r, "build", build, buildlen))) goto done;
    if ((rc = check_segments_size(r))) goto done;
    if ((rc = tb_ckpt_output_read(r->fid, s, r->why, r->whylen))) goto done;

done:
    if (rc && created) tb_sim_free(s);
    return rc;
}

/* Opens with fapl (a copy is made), reads, closes. Every object the
 * reader opened is closed by now; H5F_CLOSE_STRONG closes whatever a
 * failed HDF5 call may have left open in the file. */
static int read_open(tb_sim *s, rctx *r, const char *name, hid_t fapl, const tb_scene *sc,
                     char *build, size_t buildlen)
{
    memset(s, 0, sizeof *s);
    r->fid = -1;
    if (fapl < 0 || H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) < 0)
        return refuse_h5(r, "property lists");
    r->fid = H5Fopen(name, H5F_ACC_RDONLY, fapl);
    if (r->fid < 0) return refuse_h5(r, "does not open as HDF5");
    int rc = read_fid(s, r, sc, build, buildlen);
    h5_close(&r->fid, H5Fclose);
    return rc;
}

static int read_one(tb_sim *s, rctx *r, const tb_scene *sc, char *build, size_t buildlen)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    int rc = read_open(s, r, r->path, fapl, sc, build, buildlen);
    h5_close(&fapl, H5Pclose);
    return rc;
}

int tb_checkpoint_read_image(tb_sim *s, const void *image, size_t size, const char *label,
                             const tb_scene *sc, tb_error *err)
{
    memset(s, 0, sizeof *s);
    if (!label) label = "(image)";
    if (!image || size == 0) return tb_fail(err, TB_EINVAL, "checkpoint %s: empty file image", label);
    if (tb_h5zstd_register() < 0)
        return tb_fail(err, TB_EIO, "cannot read checkpoint %s: the zstd HDF5 filter did not register",
                       label);
    char why[TB_CKPT_WHY] = "", name[96], build[4096];
    rctx r = {.path = label, .fid = -1, .why = why, .whylen = sizeof why, .name_step = -1};
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    /* the core driver, opened on a copy of the image under a name no file
     * on disk can have (h5image.h) */
    hid_t fapl = tb_h5image_fapl();
    int rc;
    if (fapl < 0 || H5Pset_file_image(fapl, (void *)image, size) < 0) {
        rc = refuse_h5(&r, "property lists");
    } else {
        tb_h5image_name(name, sizeof name);
        rc = read_open(s, &r, name, fapl, sc, build, sizeof build);
    }
    h5_close(&fapl, H5Pclose);
    tb_h5_quiet_end(&q);
    if (rc) return tb_fail(err, TB_EINVAL, "checkpoint %s refused: %s", label, why);
    return TB_OK;
}

int tb_checkpoint_read_latest(tb_sim *s, const char *rundir, const tb_scene *sc, char *path_out,
                              size_t path_len, tb_error *err)
{
    char dir[TB_PATH_MAX];
    memset(s, 0, sizeof *s);   /* tb_sim_free(s) is safe whatever happens */
    int wd = snprintf(dir, sizeof dir, "%s/checkpoints", rundir);
    if (wd < 0 || (size_t)wd >= sizeof dir)
        return tb_fail(err, TB_EINVAL, "run folder path too long: %s", rundir);

    long long *steps;
    long count = list_checkpoints(dir, &steps);
    if (count < 0) {
        int e = errno;
        return tb_fail(err, e == ENOENT ? TB_EINVAL : TB_EIO, "no checkpoints: cannot open %s: %s",
                       dir, strerror(e));
    }
    if (count == 0) {
        free(steps);
        return tb_fail(err, TB_EINVAL, "no checkpoint in %s", dir);
    }
    if (tb_h5zstd_register() < 0) {
        free(steps);
        return tb_fail(err, TB_EIO, "cannot read checkpoints in %s: the zstd HDF5 filter did not register",
                       dir);
    }

    char (*why)[TB_CKPT_WHY] = calloc((size_t)count, sizeof *why);
    char (*paths)[TB_PATH_MAX + 64] = calloc((size_t)count, sizeof *paths);
    if (!why || !paths) {
        free(why);
        free(paths);
        free(steps);
        return tb_fail(err, TB_ENOMEM, "out of memory listing %s", dir);
    }

    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    long good = -1;
    char build[4096] = "";
    for (long k = 0; k < count && good < 0; k++) {
        ckpt_path(paths[k], sizeof paths[k], dir, steps[k]);
        rctx r = {.path = paths[k], .fid = -1, .why = why[k], .whylen = sizeof why[k],
                  .name_step = steps[k]};
        if (read_one(s, &r, sc, build, sizeof build) == TB_OK) good = k;
    }
    tb_h5_quiet_end(&q);

    int rc = TB_OK;
    if (good >= 0) {
        for (long k = 0; k < good; k++)
            fprintf(stderr, "tumbler: warning: checkpoint %s refused: %s; continuing from the older %s\n",
                    paths[k], why[k], paths[good]);
        if (strcmp(build, tb_build_string()) != 0)
            fprintf(stderr, "tumbler: warning: continuing a run written by a different build: "
                            "checkpoint %s says \"%s\", this is \"%s\"; results may not be bit-identical\n",
                    paths[good], build, tb_build_string());
        if (path_out && path_len) snprintf(path_out, path_len, "%s", paths[good]);
    } else {
        /* every reason, as far as the message holds them */
        char msg[sizeof err->msg];
        size_t used = (size_t)snprintf(msg, sizeof msg, "no usable checkpoint in %s:", dir);
        for (long k = 0; k < count && used + 1 < sizeof msg; k++)
            used += (size_t)snprintf(msg + used, sizeof msg - used, "%s %s: %s", k ? ";" : "",
                                     paths[k], why[k]);
        rc = tb_fail(err, TB_EINVAL, "%s", msg);
    }
    free(why);
    free(paths);
    free(steps);
    return rc;
}
