/* Reading a run's output (docs/output.md) or any H5MD 1.0 file: the
 * time-independent particle data and the sample index at open, then one
 * profile or one frame at a time, so a run of any length streams. */
#include "analyze.h"
#include "h5zstd.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>

static int bad(const an_run *r, const char *what, const char *why)
{
    fprintf(stderr, "tumbler-analyze: %s: %s: %s\n", r->path, what, why);
    return AN_BAD_INPUT;
}

static int exists(hid_t loc, const char *path)
{
    /* H5Lexists fails on a missing intermediate group: walk the path. */
    char buf[256];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf; (p = strchr(p, '/')) != NULL; p++) {
        *p = 0;
        if (buf[0] && H5Lexists(loc, buf, H5P_DEFAULT) <= 0) return 0;
        *p = '/';
    }
    return H5Lexists(loc, buf, H5P_DEFAULT) > 0;
}

/* Bounds on what the file claims, checked before anything is allocated
 * (docs/analysis.md, "What the reader refuses"). Counts the file cannot
 * bound itself are capped: particles at the engine's own limit
 * (engine/state/fill.c, INT32_MAX), samples so that the step and time index (16
 * bytes a sample) stays under 1 GiB, slices so that one profile of 16
 * species stays under 128 MiB. */
#define AN_MAX_PARTICLES 2147483647LL
#define AN_MAX_SAMPLES (1LL << 26)
#define AN_MAX_SLICES (1LL << 20)
#define AN_MAX_ELEMENTS (1ULL << 60)

/* A dataset's extent: rank and dims; -1 if absent or unreadable. */
static int extent(hid_t f, const char *path, hsize_t dims[3])
{
    hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t sp = H5Dget_space(d);
    int rank = H5Sget_simple_extent_ndims(sp);
    if (rank > 3 || rank < 0) rank = -1;
    else H5Sget_simple_extent_dims(sp, dims, NULL);
    H5Sclose(sp);
    H5Dclose(d);
    return rank;
}

/* a * b, saturated at AN_MAX_ELEMENTS + 1 (beyond any bound below) */
static unsigned long long mul_sat(unsigned long long a, unsigned long long b)
{
    if (a && b > (AN_MAX_ELEMENTS + 1) / a) return AN_MAX_ELEMENTS + 1;
    unsigned long long p = a * b;
    return p > AN_MAX_ELEMENTS ? AN_MAX_ELEMENTS + 1 : p;
}

/* How many elements a dataset really holds: the stored bytes of a
 * contiguous or compact one, the allocated chunks of a chunked one (each
 * decompresses to a whole chunk or fails: engine/io/h5zstd.c), the elements
 * some mapping covers in a virtual one (run.h5; a mapped file that is gone
 * reads as the fill value, a missing sample). 0 if unknown (external
 * storage, or an error). */
static unsigned long long stored_elements(hid_t d)
{
    hid_t dcpl = H5Dget_create_plist(d), ty = H5Dget_type(d);
    size_t esize = ty >= 0 ? H5Tget_size(ty) : 0;
    unsigned long long n = 0;
    if (dcpl < 0 || esize == 0 || H5Pget_external_count(dcpl) != 0) goto done;
    H5D_layout_t lay = H5Pget_layout(dcpl);
    if (lay == H5D_CONTIGUOUS || lay == H5D_COMPACT) {
        n = (unsigned long long)H5Dget_storage_size(d) / esize;
    } else if (lay == H5D_CHUNKED) {
        hsize_t cdims[H5S_MAX_RANK], nchunks = 0;
        int cr = H5Pget_chunk(dcpl, H5S_MAX_RANK, cdims);
        hid_t sp = H5Dget_space(d);   /* 1.10.8 refuses H5S_ALL here */
        herr_t e = sp >= 0 ? H5Dget_num_chunks(d, sp, &nchunks) : -1;
        if (sp >= 0) H5Sclose(sp);
        if (cr < 1 || e < 0) goto done;
        n = nchunks;
        for (int k = 0; k < cr; k++) n = mul_sat(n, cdims[k]);
    } else if (lay == H5D_VIRTUAL) {
        size_t count = 0;
        if (H5Pget_virtual_count(dcpl, &count) < 0) goto done;
        for (size_t k = 0; k < count; k++) {
            hid_t vs = H5Pget_virtual_vspace(dcpl, k);
            hssize_t np = vs >= 0 ? H5Sget_select_npoints(vs) : -1;
            if (vs >= 0) H5Sclose(vs);
            if (np < 0) { n = 0; goto done; }
            n = n + (unsigned long long)np > AN_MAX_ELEMENTS ? AN_MAX_ELEMENTS + 1 : n + (unsigned long long)np;
        }
    }
done:
    if (ty >= 0) H5Tclose(ty);
    if (dcpl >= 0) H5Pclose(dcpl);
    return n;
}

/* extent(), and refused (a message, -2) when the dims multiply past what
 * the dataset holds: a forged or truncated file must not make us allocate
 * or read what it does not have. */
static int held_extent(const an_run *r, const char *path, hsize_t dims[3])
{
    int rank = extent((hid_t)r->file, path, dims);
    if (rank < 0) return rank;
    unsigned long long claimed = 1;
    for (int k = 0; k < rank; k++) claimed = mul_sat(claimed, dims[k]);
    if (claimed == 0) return rank;
    hid_t d = H5Dopen2((hid_t)r->file, path, H5P_DEFAULT);
    unsigned long long held = d >= 0 ? stored_elements(d) : 0;
    if (d >= 0) H5Dclose(d);
    if (claimed > held) {
        char shape[100] = "", why[200];
        for (int k = 0; k < rank; k++)
            snprintf(shape + strlen(shape), sizeof shape - strlen(shape), "%s%llu", k ? " x " : "",
                     (unsigned long long)dims[k]);
        snprintf(why, sizeof why, "claims %s elements but holds at most %llu (a forged or truncated "
                 "file)", shape, held);
        bad(r, path, why);
        return -2;
    }
    return rank;
}

/* A 1-D dataset of exactly n elements, all held: AN_OK or a message. */
static int need_1d(const an_run *r, const char *path, hsize_t n)
{
    hsize_t dims[3];
    int rank = held_extent(r, path, dims);
    if (rank == -2) return AN_BAD_INPUT;
    if (rank != 1) return bad(r, path, rank < 0 ? "missing or unreadable" : "is not one-dimensional");
    if (dims[0] != n) {
        char why[96];
        snprintf(why, sizeof why, "has %llu elements, expected %llu",
                 (unsigned long long)dims[0], (unsigned long long)n);
        return bad(r, path, why);
    }
    return AN_OK;
}

/* Reads a whole 1-D dataset of n elements as mtype into buf. */
static int read_all(const an_run *r, const char *path, hid_t mtype, void *buf, hsize_t n)
{
    int rc = need_1d(r, path, n);
    if (rc || n == 0) return rc;
    hid_t d = H5Dopen2((hid_t)r->file, path, H5P_DEFAULT);
    herr_t e = H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    H5Dclose(d);
    return e < 0 ? bad(r, path, "cannot be read") : AN_OK;
}

static double attr_f64(hid_t loc, const char *obj, const char *name, double dflt)
{
    double v = dflt;
    if (H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) <= 0) return dflt;
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    hid_t sp = H5Aget_space(a);
    if (H5Sget_simple_extent_npoints(sp) != 1 || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) v = dflt;
    H5Sclose(sp);
    H5Aclose(a);
    return v;
}

/* species_names: fixed-length (the engine) or variable-length (h5py). */
static int species_names(an_run *r, const char *obj)
{
    hid_t f = (hid_t)r->file;
    if (!exists(f, obj) || H5Aexists_by_name(f, obj, "species_names", H5P_DEFAULT) <= 0) return 0;
    hid_t a = H5Aopen_by_name(f, obj, "species_names", H5P_DEFAULT, H5P_DEFAULT);
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    hssize_t n = H5Sget_simple_extent_npoints(sp);
    int got = 0;
    if (H5Tget_class(t) == H5T_STRING && n > 0 && n <= AN_MAX_SPECIES) {
        if (H5Tis_variable_str(t) > 0) {
            char *s[AN_MAX_SPECIES] = {0};
            hid_t mt = H5Tcopy(H5T_C_S1);
            H5Tset_size(mt, H5T_VARIABLE);
            if (H5Aread(a, mt, s) >= 0) {
                for (hssize_t i = 0; i < n; i++) snprintf(r->species[i], sizeof r->species[i], "%s", s[i] ? s[i] : "");
                got = (int)n;
                H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, s);
            }
            H5Tclose(mt);
        } else {
            size_t len = H5Tget_size(t);
            char *buf = calloc((size_t)n, len + 1);
            hid_t mt = H5Tcopy(H5T_C_S1);
            H5Tset_size(mt, len + 1);
            if (buf && H5Aread(a, mt, buf) >= 0) {
                for (hssize_t i = 0; i < n; i++)
                    snprintf(r->species[i], sizeof r->species[i], "%s", buf + (size_t)i * (len + 1));
                got = (int)n;
            }
            H5Tclose(mt);
            free(buf);
        }
    }
    H5Sclose(sp);
    H5Tclose(t);
    H5Aclose(a);
    if (got == 1 && r->species[0][0] == 0) got = 0;   /* the engine's "" for none */
    return got;
}

/* step and time of a series group: both of length n, checked before
 * they are allocated; steps and times strictly increasing over the samples
 * present (a sample whose segment file is gone reads as step -1, time NaN:
 * docs/output.md). */
static int series_index(an_run *r, const char *grp, long long n, long long **step, double **time)
{
    char p[128], pt[128];
    snprintf(p, sizeof p, "%s/step", grp);
    snprintf(pt, sizeof pt, "%s/time", grp);
    int has_time = exists((hid_t)r->file, pt);   /* H5MD allows step without time */
    int rc = need_1d(r, p, (hsize_t)n);
    if (!rc && has_time) rc = need_1d(r, pt, (hsize_t)n);
    if (rc) return rc;
    *step = malloc(sizeof **step * (size_t)(n ? n : 1));
    *time = malloc(sizeof **time * (size_t)(n ? n : 1));
    if (!*step || !*time) return bad(r, grp, "out of memory");
    if ((rc = read_all(r, p, H5T_NATIVE_LLONG, *step, (hsize_t)n))) return rc;
    if (has_time) {
        if ((rc = read_all(r, pt, H5T_NATIVE_DOUBLE, *time, (hsize_t)n))) return rc;
    } else {
        for (long long i = 0; i < n; i++)
            (*time)[i] = (*step)[i] == -1 ? NAN : (double)(*step)[i] * r->dt;
    }
    long long prev = -1;
    for (long long i = 0; i < n; i++) {
        long long st = (*step)[i];
        double t = (*time)[i];
        if (st == -1 && isnan(t)) continue;   /* missing */
        char why[200];
        if (!isfinite(t)) {
            snprintf(why, sizeof why, "sample %lld (step %lld) has time %g", i, st, t);
            return bad(r, has_time ? pt : p, why);
        }
        if (prev >= 0 && st <= (*step)[prev]) {
            snprintf(why, sizeof why, "is not strictly increasing: sample %lld has step %lld after "
                     "step %lld (duplicated or reordered samples)", i, st, (*step)[prev]);
            return bad(r, p, why);
        }
        if (prev >= 0 && !(t > (*time)[prev])) {
            snprintf(why, sizeof why, "is not strictly increasing: sample %lld has time %.17g after "
                     "%.17g (time running backwards)", i, t, (*time)[prev]);
            return bad(r, has_time ? pt : p, why);
        }
        prev = i;
    }
    return AN_OK;
}

/* A run folder whose output/ holds more segment files than its run.h5 maps:
 * the last invocation stopped between writing a segment and rewriting the
 * index (a kill; or one is running now). The samples read are still right,
 * only the newest are missing: a warning, and the command that settles it. */
static void warn_stale_index(const an_run *r, const char *rundir, double nsegments)
{
    char dir[4200];
    snprintf(dir, sizeof dir, "%s/output", rundir);
    DIR *d = opendir(dir);
    if (!d || !(nsegments >= 0)) {
        if (d) closedir(d);
        return;
    }
    long long files = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        size_t n = strlen(e->d_name);
        if (n > 7 && !strncmp(e->d_name, "seg-", 4) && !strcmp(e->d_name + n - 3, ".h5")) files++;
    }
    closedir(d);
    if (files > (long long)nsegments)
        fprintf(stderr,
                "tumbler-analyze: warning: %s maps %.0f segments but %s holds %lld: the newest samples are not "
                "in the index (an invocation stopped before rewriting it, or one is running now); "
                "`tumbler advance %s --steps 0` brings it up to date\n",
                r->path, nsegments, dir, files, rundir);
}

/* A file with frames and no observables/axial_volume (another code's
 * H5MD): its profiles are computed from the frames (axial.c), one per
 * frame, in slices of AN_FRAME_SLICE_WIDTH from z = 0 over the drum's
 * length: box/edges, else the first present frame's reach max(z + d/2). */
static int profiles_from_frames(an_run *r)
{
    long long N = r->nparticles;
    r->frame_buf = malloc(sizeof *r->frame_buf * 3 * (size_t)(N ? N : 1));
    r->z_buf = malloc(sizeof *r->z_buf * (size_t)(N ? N : 1));
    r->profile_step = malloc(sizeof *r->profile_step * (size_t)r->nframes);
    r->profile_time = malloc(sizeof *r->profile_time * (size_t)r->nframes);
    if (!r->frame_buf || !r->z_buf || !r->profile_step || !r->profile_time) return bad(r, "particles", "out of memory");
    double L = r->box[2];
    for (long long t = 0; !(L > 0) && t < r->nframes; t++) {
        int got = an_run_frame(r, t, r->frame_buf);
        if (got == AN_BAD_INPUT) return got;
        if (got == 1) continue;
        for (long long p = 0; p < N; p++) L = fmax(L, r->frame_buf[3 * p + 2] + 0.5 * r->diameter[p]);
        if (!(L > 0)) L = AN_FRAME_SLICE_WIDTH;   /* everything below z = 0: one slice */
    }
    int S = an_axial_nslices(L, AN_FRAME_SLICE_WIDTH);
    if (S < 0) {
        char why[160];
        snprintf(why, sizeof why, "a drum of length %g gives more than %d slices of %g for the axial profiles", L,
                 AN_AXIAL_MAX_SLICES, AN_FRAME_SLICE_WIDTH);
        return bad(r, r->box[2] > 0 ? "particles/all/box/edges" : "particles/all/position/value", why);
    }
    memcpy(r->profile_step, r->frame_step, sizeof *r->profile_step * (size_t)r->nframes);
    memcpy(r->profile_time, r->frame_time, sizeof *r->profile_time * (size_t)r->nframes);
    r->nprofiles = r->nframes;
    r->nslices = S;
    r->slice_width = AN_FRAME_SLICE_WIDTH;
    r->profiles_from_frames = 1;
    return AN_OK;
}

int an_run_open(an_run *r, const char *path)
{
    memset(r, 0, sizeof *r);
    r->file = -1;
    r->records_file = -1;
    struct stat st;
    int isdir = stat(path, &st) == 0 && S_ISDIR(st.st_mode);
    if (isdir && an_records_only(path, r->path, sizeof r->path))
        isdir = 0;   /* unpacked, nothing recorded since: its records alone */
    else if (isdir)
        snprintf(r->path, sizeof r->path, "%s/output/run.h5", path);
    else
        snprintf(r->path, sizeof r->path, "%s", path);
    if (stat(r->path, &st) != 0) {
        fprintf(stderr, "tumbler-analyze: %s: no such file%s\n", r->path,
                isdir ? " (has the run advanced?)" : "");
        return AN_BAD_INPUT;
    }
    if (tb_h5zstd_register() < 0) return bad(r, "zstd filter", "cannot be registered");
    if (an_h5_probe(r->path) != AN_OK) return AN_BAD_INPUT;
    hid_t f = -1;
    H5E_BEGIN_TRY { f = H5Fopen(r->path, H5F_ACC_RDONLY, H5P_DEFAULT); } H5E_END_TRY;
    if (f < 0) return bad(r, "file", "not an HDF5 file, or unreadable");
    r->file = f;
    r->dt = attr_f64(f, ".", "dt", 1.0);
    r->omega = attr_f64(f, ".", "omega", 0.0);
    if (isdir) warn_stale_index(r, path, attr_f64(f, ".", "nsegments", NAN));

    int rc = AN_OK;
    H5E_BEGIN_TRY {
        r->nspecies = species_names(r, "particles/all/species");
        if (r->nspecies == 0) r->nspecies = species_names(r, "observables/axial_volume");

        hsize_t dims[3];
        int has_pos = exists(f, "particles/all/position/value");
        if (has_pos) {
            const char *v = "particles/all/position/value";
            int rank = held_extent(r, v, dims);
            if (rank == -2) { rc = AN_BAD_INPUT; goto out; }
            if (rank != 3 || dims[2] != 3) {
                rc = bad(r, v, "is not T x N x 3");
                goto out;
            }
            if (dims[1] > (hsize_t)AN_MAX_PARTICLES || dims[0] > (hsize_t)AN_MAX_SAMPLES) {
                char why[160];
                snprintf(why, sizeof why, "claims %llu frames of %llu particles (at most %lld and %lld)",
                         (unsigned long long)dims[0], (unsigned long long)dims[1], AN_MAX_SAMPLES,
                         AN_MAX_PARTICLES);
                rc = bad(r, v, why);
                goto out;
            }
            r->nframes = (long long)dims[0];
            r->nparticles = (long long)dims[1];
            if ((rc = need_1d(r, "particles/all/species", dims[1])) ||
                (rc = need_1d(r, "particles/all/diameter", dims[1])))
                goto out;
            size_t n = (size_t)(r->nparticles ? r->nparticles : 1);
            r->species_of = malloc(sizeof *r->species_of * n);
            r->diameter = malloc(sizeof *r->diameter * n);
            if (!r->species_of || !r->diameter) { rc = bad(r, "particles", "out of memory"); goto out; }
            if ((rc = read_all(r, "particles/all/species", H5T_NATIVE_INT, r->species_of, (hsize_t)r->nparticles)) ||
                (rc = read_all(r, "particles/all/diameter", H5T_NATIVE_DOUBLE, r->diameter, (hsize_t)r->nparticles)) ||
                (rc = series_index(r, "particles/all/position", r->nframes, &r->frame_step, &r->frame_time)))
                goto out;
            int maxs = -1;
            for (long long p = 0; p < r->nparticles; p++) {
                if (r->species_of[p] < 0 || r->species_of[p] >= AN_MAX_SPECIES) {
                    rc = bad(r, "particles/all/species", "has an index outside 0..15");
                    goto out;
                }
                if (r->species_of[p] > maxs) maxs = r->species_of[p];
                if (!(r->diameter[p] > 0) || !isfinite(r->diameter[p])) { rc = bad(r, "particles/all/diameter", "has a diameter <= 0, infinite or NaN"); goto out; }
            }
            if (maxs + 1 > r->nspecies) {
                for (int c = r->nspecies; c <= maxs; c++) snprintf(r->species[c], sizeof r->species[c], "species%d", c);
                r->nspecies = maxs + 1;
            }
            if (exists(f, "particles/all/box/edges") && extent(f, "particles/all/box/edges", dims) == 1 && dims[0] == 3)
                read_all(r, "particles/all/box/edges", H5T_NATIVE_DOUBLE, r->box, 3);
        }
        if (exists(f, "observables/axial_volume/value")) {
            const char *v = "observables/axial_volume/value";
            int rank = held_extent(r, v, dims);
            if (rank == -2) { rc = AN_BAD_INPUT; goto out; }
            if (rank != 3) { rc = bad(r, v, "is not T x K x S"); goto out; }
            if (dims[1] < 1 || dims[1] > AN_MAX_SPECIES || dims[2] < 1 ||
                dims[2] > (hsize_t)AN_MAX_SLICES || dims[0] > (hsize_t)AN_MAX_SAMPLES) {
                char why[200];
                snprintf(why, sizeof why, "claims %llu profiles of %llu species and %llu slices "
                         "(1 to %d species, 1 to %lld slices, at most %lld profiles)",
                         (unsigned long long)dims[0], (unsigned long long)dims[1],
                         (unsigned long long)dims[2], AN_MAX_SPECIES, AN_MAX_SLICES, AN_MAX_SAMPLES);
                rc = bad(r, v, why);
                goto out;
            }
            if (r->nspecies == 0) {
                for (hsize_t c = 0; c < dims[1] && c < AN_MAX_SPECIES; c++)
                    snprintf(r->species[c], sizeof r->species[c], "species%d", (int)c);
                r->nspecies = (int)dims[1];
            }
            if (dims[1] != (hsize_t)r->nspecies) {
                rc = bad(r, v, "has a species count that differs from species_names");
                goto out;
            }
            r->nprofiles = (long long)dims[0];
            r->nslices = (int)dims[2];
            r->slice_width = attr_f64(f, "observables/axial_volume", "slice_width", NAN);
            if (!(r->slice_width > 0) || !isfinite(r->slice_width)) { rc = bad(r, "observables/axial_volume", "has no slice_width attribute > 0"); goto out; }
            if ((rc = series_index(r, "observables/axial_volume", r->nprofiles, &r->profile_step, &r->profile_time)))
                goto out;
        }
        if (!has_pos && r->nprofiles == 0 && !exists(f, "observables/axial_volume"))
            rc = attr_f64(f, ".", "nsegments", NAN) == 0
                     ? bad(r, "file", "maps no segments yet: the run has not recorded a sample (advance it further)")
                     : bad(r, "file", "has neither particles/all/position nor observables/axial_volume: not a run's output or H5MD file");
    out:;
    } H5E_END_TRY;
    if (!rc && isdir) rc = an_records_join(r, path);   /* a run's whole record */
    if (!rc && r->nprofiles == 0 && r->nframes > 0) {
        int recorded = 0;
        H5E_BEGIN_TRY { recorded = exists(f, "observables/axial_volume"); } H5E_END_TRY;
        if (!recorded) rc = profiles_from_frames(r);
    }
    if (rc) an_run_close(r);
    return rc;
}

void an_run_close(an_run *r)
{
    if (r->file >= 0) H5Fclose((hid_t)r->file);
    r->file = -1;
    an_records_close(r);
    free(r->species_of);
    free(r->diameter);
    free(r->frame_step);
    free(r->frame_time);
    free(r->profile_step);
    free(r->profile_time);
    free(r->frame_buf);
    free(r->z_buf);
    r->frame_buf = NULL;
    r->z_buf = NULL;
    r->species_of = NULL;
    r->diameter = NULL;
    r->frame_step = r->profile_step = NULL;
    r->frame_time = r->profile_time = NULL;
}

double an_run_rev(const an_run *r, double t)
{
    return r->omega > 0 ? t * r->omega / (2 * M_PI) : t;
}

const char *an_run_rev_unit(const an_run *r)
{
    return r->omega > 0 ? "rev" : "t";
}

int an_run_need_profiles(const an_run *r, const char *product)
{
    if (r->nprofiles > 0 && r->profiles_from_frames)
        fprintf(stderr, "tumbler-analyze: note: %s has no observables/axial_volume: %s computes the axial profiles "
                "from its %lld frames (slices of %g from z = 0, exact sphere-slab volumes; docs/analysis.md)\n",
                r->path, product, r->nframes, r->slice_width);
    if (r->nprofiles > 0) return AN_OK;
    fprintf(stderr, "tumbler-analyze: %s: %s needs observables/axial_volume, and the file has %s\n",
            r->path, product, r->nslices || r->profile_step ? "no samples of it (empty run?)" : "none");
    return AN_BAD_INPUT;
}

int an_run_need_frames(const an_run *r, const char *product)
{
    if (r->nframes > 0 && r->nparticles > 0) return AN_OK;
    fprintf(stderr, "tumbler-analyze: %s: %s needs frames (particles/all/position), and the file has %s\n",
            r->path, product, r->frame_step ? "none recorded yet (empty run?)" : "none");
    return AN_BAD_INPUT;
}

/* One sample t of a T x A x B dataset, as mtype. */
static int read_sample(const an_run *r, const char *path, long long t, hsize_t a, hsize_t b,
                       hid_t mtype, void *buf)
{
    int rc = AN_OK;
    H5E_BEGIN_TRY {
        hid_t d = H5Dopen2((hid_t)r->file, path, H5P_DEFAULT);
        hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
        hsize_t start[3] = {(hsize_t)t, 0, 0}, count[3] = {1, a, b};
        hid_t ms = H5Screate_simple(3, count, NULL);
        if (d < 0 || fs < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
            H5Dread(d, mtype, ms, fs, H5P_DEFAULT, buf) < 0) {
            char why[96];
            snprintf(why, sizeof why, "sample %lld cannot be read (a segment file damaged?)", t);
            rc = bad(r, path, why);
        }
        H5Sclose(ms);
        if (fs >= 0) H5Sclose(fs);
        if (d >= 0) H5Dclose(d);
    } H5E_END_TRY;
    return rc;
}

/* Profile t of a file without recorded ones: frame t's (axial.c). */
static int profile_of_frame(const an_run *r, long long t, double *vol)
{
    int got = an_run_frame(r, t, r->frame_buf);
    if (got) return got;
    for (long long p = 0; p < r->nparticles; p++) r->z_buf[p] = r->frame_buf[3 * p + 2];
    an_axial_volumes(r->z_buf, r->diameter, r->species_of, r->nparticles, r->nspecies, r->nslices, r->slice_width,
                     vol);
    return AN_OK;
}

int an_run_profile(const an_run *r, long long t, double *vol)
{
    if (r->profiles_from_frames) return profile_of_frame(r, t, vol);
    if (t < r->nrecords) return an_records_profile(r, t, vol);
    t -= r->nrecords;
    int rc = read_sample(r, "observables/axial_volume/value", t, (hsize_t)r->nspecies,
                         (hsize_t)r->nslices, H5T_NATIVE_DOUBLE, vol);
    if (rc) return rc;
    long long n = (long long)r->nspecies * r->nslices;
    for (long long i = 0; i < n; i++)
        if (isnan(vol[i])) return 1;
    /* a sliver cut at a sphere's edge can round to about -1e-16 d^3; less
     * than -1e-12 is not rounding */
    for (long long i = 0; i < n; i++)
        if (!isfinite(vol[i]) || vol[i] < -1e-12) {
            char why[200];
            snprintf(why, sizeof why, "sample %lld has volume %g for species %lld in slice %lld "
                     "(finite and >= 0 expected)", t, vol[i], i / r->nslices, i % r->nslices);
            return bad(r, "observables/axial_volume/value", why);
        }
    return AN_OK;
}

int an_run_frame(const an_run *r, long long t, float *pos)
{
    int rc = read_sample(r, "particles/all/position/value", t, (hsize_t)r->nparticles, 3,
                         H5T_NATIVE_FLOAT, pos);
    if (rc) return rc;
    for (long long i = 0; i < 3 * r->nparticles; i++)
        if (isnan(pos[i])) return 1;
    return AN_OK;
}

long long an_select(const an_run *r, const double *time, long long nsamples,
                    double at_rev, int n, long long *last, const char *what)
{
    /* a sample "at revolution k" is taken after step ceil(k T / dt), up to a
     * step later than k T: allow one step's worth */
    double tol = 1e-6 + (r->omega > 0 ? r->dt * r->omega / (2 * M_PI) : 0);
    long long k = -1;
    for (long long t = 0; t < nsamples; t++)
        if (an_run_rev(r, time[t]) <= at_rev + tol) k = t;
    if (k < 0) {
        long long lost = 0, t0 = -1;
        for (long long t = 0; t < nsamples; t++) {
            if (isnan(time[t])) lost++;
            else if (t0 < 0) t0 = t;
        }
        if (t0 < 0)
            fprintf(stderr, "tumbler-analyze: %s: every %s is missing (%lld samples: their segment files are gone)\n",
                    r->path, what, lost);
        else
            fprintf(stderr, "tumbler-analyze: %s: no %s at or before %s %g (the first is at %g)\n",
                    r->path, what, an_run_rev_unit(r), at_rev, an_run_rev(r, time[t0]));
        return -1;
    }
    *last = k;
    long long first = k - (n - 1);
    return first < 0 ? 0 : first;
}

int an_out_paths(const char *prefix, char *png, char *csv, size_t n)
{
    if ((size_t)snprintf(png, n, "%s.png", prefix) >= n || (size_t)snprintf(csv, n, "%s.csv", prefix) >= n) {
        fprintf(stderr, "tumbler-analyze: output name too long: %s\n", prefix);
        return AN_USAGE;
    }
    return AN_OK;
}
