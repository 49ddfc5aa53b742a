/* A run folder's whole record: a folder unpacked from a saved state
 * (runs/validation/run.sh save) holds the profiles from revolution 1 in
 * RUNDIR/records.h5 and only those written since the unpack in
 * RUNDIR/output/run.h5. The profiles of records.h5 before run.h5's first
 * one go first, so every product reads one series (docs/analysis.md,
 * "A run's whole record"). */
#include "analyze.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int refuse(const char *path, const char *what, const char *why)
{
    fprintf(stderr, "tumbler-analyze: %s: %s: %s\n", path, what, why);
    return AN_BAD_INPUT;
}

static int read_1d(hid_t f, const char *path, hid_t mtype, void *buf, hsize_t n)
{
    hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t sp = H5Dget_space(d);
    hsize_t dims[1] = {0};
    int ok = H5Sget_simple_extent_ndims(sp) == 1 && H5Sget_simple_extent_dims(sp, dims, NULL) == 1 && dims[0] == n &&
             (n == 0 || H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    H5Sclose(sp);
    H5Dclose(d);
    return ok ? 0 : -1;
}

int an_records_join(an_run *r, const char *rundir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/records.h5", rundir);
    struct stat st;
    if (stat(path, &st) != 0 || r->nslices < 1) return AN_OK;   /* nothing earlier to join */
    if (an_h5_probe(path) != AN_OK) return AN_BAD_INPUT;
    hid_t f = -1;
    H5E_BEGIN_TRY { f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT); } H5E_END_TRY;
    if (f < 0) return refuse(path, "file", "not an HDF5 file, or unreadable");
    const char *v = "observables/axial_volume/value";
    int rc = AN_OK;
    long long *step = NULL;
    double *time = NULL;
    H5E_BEGIN_TRY {
        hid_t d = H5Dopen2(f, v, H5P_DEFAULT);
        hsize_t dims[3] = {0, 0, 0};
        int rank = -1;
        if (d >= 0) {
            hid_t sp = H5Dget_space(d);
            rank = H5Sget_simple_extent_ndims(sp);
            if (rank == 3) H5Sget_simple_extent_dims(sp, dims, NULL);
            H5Sclose(sp);
            H5Dclose(d);
        }
        if (rank != 3) rc = refuse(path, v, "missing or not T x K x S");
        else if (dims[1] != (hsize_t)r->nspecies || dims[2] != (hsize_t)r->nslices)
            rc = refuse(path, v, "has other species or slices than output/run.h5: not this run's records");
        long long n = rc ? 0 : (long long)dims[0];
        step = malloc(sizeof *step * (size_t)(n + r->nprofiles + 1));
        time = malloc(sizeof *time * (size_t)(n + r->nprofiles + 1));
        if (!rc && (!step || !time)) rc = refuse(path, "records", "out of memory");
        if (!rc && (read_1d(f, "observables/axial_volume/step", H5T_NATIVE_LLONG, step, (hsize_t)n) ||
                    read_1d(f, "observables/axial_volume/time", H5T_NATIVE_DOUBLE, time, (hsize_t)n)))
            rc = refuse(path, "observables/axial_volume/step, time", "missing, unreadable or not of T elements");
        if (!rc) {
            /* the earlier ones: before run.h5's first recorded step */
            long long first = -1;
            for (long long p = 0; p < r->nprofiles && first < 0; p++)
                if (!isnan(r->profile_time[p])) first = r->profile_step[p];
            long long keep = 0;
            while (keep < n && (first < 0 || step[keep] < first)) keep++;
            if (r->nprofiles) {
                memcpy(step + keep, r->profile_step, sizeof *step * (size_t)r->nprofiles);
                memcpy(time + keep, r->profile_time, sizeof *time * (size_t)r->nprofiles);
            }
            free(r->profile_step);
            free(r->profile_time);
            r->profile_step = step;
            r->profile_time = time;
            step = NULL;
            time = NULL;
            r->nrecords = keep;
            r->nprofiles += keep;
            r->records_file = f;
            f = -1;
            if (keep)
                fprintf(stderr, "tumbler-analyze: note: %s: %lld earlier profiles from %s, then output/run.h5's\n",
                        rundir, keep, path);
        }
    } H5E_END_TRY;
    free(step);
    free(time);
    if (f >= 0) H5Fclose(f);
    return rc;
}

int an_records_profile(const an_run *r, long long t, double *vol)
{
    int rc = AN_OK;
    H5E_BEGIN_TRY {
        hid_t d = H5Dopen2((hid_t)r->records_file, "observables/axial_volume/value", H5P_DEFAULT);
        hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
        hsize_t start[3] = {(hsize_t)t, 0, 0}, count[3] = {1, (hsize_t)r->nspecies, (hsize_t)r->nslices};
        hid_t ms = H5Screate_simple(3, count, NULL);
        if (d < 0 || fs < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
            H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, vol) < 0) {
            fprintf(stderr, "tumbler-analyze: records.h5 of %s: observables/axial_volume/value: sample %lld cannot be "
                            "read\n", r->path, t);
            rc = AN_BAD_INPUT;
        }
        H5Sclose(ms);
        if (fs >= 0) H5Sclose(fs);
        if (d >= 0) H5Dclose(d);
    } H5E_END_TRY;
    if (rc) return rc;
    for (long long i = 0; i < (long long)r->nspecies * r->nslices; i++)
        if (isnan(vol[i])) return 1;
    return AN_OK;
}

void an_records_close(an_run *r)
{
    if (r->records_file > 0) H5Fclose((hid_t)r->records_file);
    r->records_file = -1;
    r->nrecords = 0;
}

int an_records_only(const char *rundir, char *path, size_t n)
{
    char rec[4200], idx[4200];
    snprintf(rec, sizeof rec, "%s/records.h5", rundir);
    snprintf(idx, sizeof idx, "%s/output/run.h5", rundir);
    struct stat st;
    if (stat(rec, &st) != 0) return 0;
    int none = stat(idx, &st) != 0;
    if (!none) {
        hid_t f = -1;
        double nseg = NAN;
        H5E_BEGIN_TRY {
            f = H5Fopen(idx, H5F_ACC_RDONLY, H5P_DEFAULT);
            if (f >= 0 && H5Aexists(f, "nsegments") > 0) {
                hid_t a = H5Aopen(f, "nsegments", H5P_DEFAULT);
                if (a >= 0 && H5Aread(a, H5T_NATIVE_DOUBLE, &nseg) < 0) nseg = NAN;
                if (a >= 0) H5Aclose(a);
            }
            if (f >= 0) H5Fclose(f);
        } H5E_END_TRY;
        none = nseg == 0;
    }
    if (!none || (size_t)snprintf(path, n, "%s", rec) >= n) return 0;
    fprintf(stderr, "tumbler-analyze: note: %s: output/run.h5 %s: reading %s alone\n", rundir,
            stat(idx, &st) != 0 ? "is absent" : "maps no segment yet", rec);
    return 1;
}
