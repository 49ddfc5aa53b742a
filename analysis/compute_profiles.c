/* Compute steps of the axial products (compute.h): spacetime's majority,
 * the volume-weighted fractions of profiles and radial, surface's columns.
 * No I/O. */
#include "compute.h"

void an_majority(const double *vol, int K, int S, int valid, signed char *major, double *sum)
{
    for (int k = 0; k < S; k++) {
        double s = 0, best = -1;
        int m = AN_NO_MAJORITY;
        for (int c = 0; c < K; c++) {
            double v = vol[c * S + k];
            s += v;
            if (valid && v > best) { best = v; m = c; }
        }
        if (!(s > 0)) m = AN_NO_MAJORITY;   /* also NaN: a missing sample */
        major[k] = (signed char)m;
        sum[k] = s;
    }
}

int an_fractions(const double *acc, int K, int S, double min_volume, double *phi, double *sum, char *keep)
{
    int sparse = 0;
    for (int k = 0; k < S; k++) {
        double s = 0;
        for (int c = 0; c < K; c++) s += acc[c * S + k];
        for (int c = 0; c < K; c++) phi[c * S + k] = s > 0 ? acc[c * S + k] / s : 0;
        sum[k] = s;
        keep[k] = s >= min_volume;
        sparse += !keep[k];
    }
    return sparse;
}

int an_surface_column(long long idx, long long present, int ncol)
{
    return (int)(idx * ncol / present);
}

int an_surface_columns(const double *acc_sp, const double *acc_all, const double *rev_sum, const int *n, int ncol,
                       int S, double *rev, double *phi)
{
    int nx = 0;
    for (int c = 0; c < ncol; c++) {
        if (!n[c]) continue;
        rev[nx] = rev_sum[c] / n[c];
        for (int k = 0; k < S; k++) {
            double all = acc_all[(long long)c * S + k];
            phi[(long long)nx * S + k] = all > 0 ? acc_sp[(long long)c * S + k] / all : 0;
        }
        nx++;
    }
    return nx;
}
