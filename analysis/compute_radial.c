/* Compute steps of radial (compute.h): the free-surface fit and the slices
 * parallel to it (MODEL.md; the paper's Figs. 4, 9, after Rapaport 2007).
 * No I/O. */
#include "compute.h"

#include <math.h>
#include <stdlib.h>

int an_surface_fit(const float *pos, const double *diam, long long n,
                   double bin, double *slope, double *intercept,
                   double *xlo, double *xhi)
{
    if (n < 1 || !(bin > 0)) return -1;
    double x0 = INFINITY, x1 = -INFINITY;
    for (long long p = 0; p < n; p++) {
        double x = pos[3 * p], r = 0.5 * diam[p];
        if (x - r < x0) x0 = x - r;
        if (x + r > x1) x1 = x + r;
    }
    int nb = (int)ceil((x1 - x0) / bin);
    if (nb < 3 || nb > 10000000) return -1;
    double *top = malloc(sizeof *top * (size_t)nb);
    if (!top) return -1;
    for (int b = 0; b < nb; b++) top[b] = -INFINITY;
    for (long long p = 0; p < n; p++) {
        int b = (int)((pos[3 * p] - x0) / bin);
        if (b < 0) b = 0;
        if (b >= nb) b = nb - 1;
        double y = pos[3 * p + 1] + 0.5 * diam[p];
        if (y > top[b]) top[b] = y;
    }
    double span = x1 - x0, a = x0 + span / 6, e = x1 - span / 6;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (int b = 0; b < nb; b++) {
        double xc = x0 + (b + 0.5) * bin;
        if (xc < a || xc > e || top[b] == -INFINITY) continue;
        sx += xc;
        sy += top[b];
        sxx += xc * xc;
        sxy += xc * top[b];
        m++;
    }
    free(top);
    double det = m * sxx - sx * sx;
    if (m < 3 || !(det > 0)) return -1;
    *slope = (m * sxy - sx * sy) / det;
    *intercept = (sy - *slope * sx) / m;
    *xlo = a;
    *xhi = e;
    return 0;
}

void an_radial_grid_of(const float *pos, const double *diam, long long n, double D, double dmax, double width,
                       an_radial_grid *g)
{
    double reach = 0;
    for (long long p = 0; p < n; p++) {
        double d = hypot(pos[3 * p], pos[3 * p + 1]) + diam[p];
        if (d > reach) reach = d;
    }
    if (D > 0 && 0.5 * D + dmax > reach) reach = 0.5 * D + dmax;
    g->width = width;
    g->kmin = (int)floor(-reach / width) - 1;
    g->nk = (int)ceil(reach / width) + 1 - g->kmin;
}

void an_radial_accumulate(const float *pos, const double *diam, const int *species, long long n, double slope,
                          double c0, double xa, double xb, const an_radial_grid *g, double *acc)
{
    double th = atan(slope), cs = cos(th), sn = sin(th), w = g->width;
    /* the region: the fit's x range, measured along the surface */
    double xm = 0.5 * (xa + xb), ym = slope * xm + c0;
    double vm = xm * cs + ym * sn, half = 0.5 * (xb - xa) / cs;
    for (long long p = 0; p < n; p++) {
        double x = pos[3 * p], y = pos[3 * p + 1], rad = 0.5 * diam[p];
        if (fabs(x * cs + y * sn - vm) > half) continue;
        double up = -x * sn + y * cs;
        int k0 = (int)floor((up - rad) / w), k1 = (int)floor((up + rad) / w);
        for (int k = k0; k <= k1; k++) {
            int i = k - g->kmin;
            if (i < 0 || i >= g->nk) continue;
            acc[(size_t)species[p] * g->nk + i] += an_slab_volume(rad, k * w - up, (k + 1) * w - up);
        }
    }
}

void an_occupied(const double *acc, int K, int nk, int *i0, int *i1)
{
    *i0 = nk;
    *i1 = -1;
    for (int i = 0; i < nk; i++) {
        double s = 0;
        for (int c = 0; c < K; c++) s += acc[(size_t)c * nk + i];
        if (s > 0) {
            if (i < *i0) *i0 = i;
            *i1 = i;
        }
    }
}

void an_mean_sd(double sum, double sumsq, int n, double *mean, double *sd)
{
    *mean = sum / n;
    *sd = n > 1 ? sqrt(fmax(0, (sumsq - n * *mean * *mean) / (n - 1))) : 0;
}
