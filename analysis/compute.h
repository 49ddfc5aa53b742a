/* The products' compute steps (compute_profiles.c, compute_radial.c,
 * compute_render.c, axial.c): plain arrays and structs in, results out, no
 * file, no plot, so that each can be unit-tested (tests/test_analysis_*.c)
 * and the products read -> compute -> draw. Volumes are laid out as the
 * profiles are: vol[c * S + k] for species c of K and slice k of S. */
#ifndef AN_COMPUTE_H
#define AN_COMPUTE_H

#include "axial.h"
#include "render.h"

/* No species: a slice without volume (or an unreadable sample). */
#define AN_NO_MAJORITY (-1)

/* spacetime: major[k] := the species with the largest volume in slice k
 * (the first of equals), AN_NO_MAJORITY where the slice holds none or
 * valid is 0; sum[k] := the slice's total volume. */
void an_majority(const double *vol, int K, int S, int valid, signed char *major, double *sum);

/* profiles, radial: the volume-weighted fractions of summed volumes acc:
 * phi[c * S + k] = acc[c * S + k] / sum[k] (0 where sum[k] = 0), sum[k]
 * the slice's total, keep[k] = sum[k] >= min_volume. Returns how many
 * slices are not kept (sparse). */
int an_fractions(const double *acc, int K, int S, double min_volume, double *phi, double *sum, char *keep);

/* surface: the picture's column of the idx-th of `present` samples in
 * ncol columns (equal runs of successive samples). */
int an_surface_column(long long idx, long long present, int ncol);
/* surface: for the ncol columns, each the sums of the species' volume
 * acc_sp and of all volumes acc_all per slice, rev_sum the sum of its
 * samples' revolutions and n their count: packs the columns that hold a
 * sample to the front, rev[j] their mean revolution and
 * phi[j * S + k] = acc_sp / acc_all (0 where acc_all is 0). Returns their
 * number. */
int an_surface_columns(const double *acc_sp, const double *acc_all, const double *rev_sum, const int *n, int ncol,
                       int S, double *rev, double *phi);

/* radial: the free-surface fit, in bins of width bin in x, surface
 * height per bin = max(y + d/2); a line through the bins of the inner 2/3
 * of the occupied x span. pos as frames store it (float, 3 per particle).
 * Returns 0, or -1 (too few bins). */
int an_surface_fit(const float *pos, const double *diam, long long n, double bin, double *slope,
                   double *intercept, double *xlo, double *xhi);

/* radial: the slices parallel to the free surface of one frame. */
typedef struct {
    double width;             /* W */
    int kmin, nk;             /* slices k = kmin .. kmin + nk - 1, u in [k W, (k + 1) W) */
} an_radial_grid;
/* The slices that cover the bed's reach from the axis (its particles', and
 * the drum's radius D/2 + dmax if D > 0), with one to spare each side. */
void an_radial_grid_of(const float *pos, const double *diam, long long n, double D, double dmax, double width,
                       an_radial_grid *g);
/* Adds to acc[c * nk + i] the exact volume of each sphere within the
 * fitted region (the fit's x range xa..xb, measured along the surface of
 * slope `slope` through intercept c0) in slice kmin + i, by its distance
 * u = -x sin(theta) + y cos(theta) from the axis, theta = atan(slope). */
void an_radial_accumulate(const float *pos, const double *diam, const int *species, long long n, double slope,
                          double c0, double xa, double xb, const an_radial_grid *g, double *acc);
/* The occupied slices of acc: [*i0, *i1] (empty: *i1 < *i0). */
void an_occupied(const double *acc, int K, int nk, int *i0, int *i1);
/* Mean and sample standard deviation of n values given their sum and
 * sum of squares (sd 0 for one value). */
void an_mean_sd(double sum, double sumsq, int n, double *mean, double *sd);

/* render: the particles of a view. keep[p] := z of particle p within
 * [zlo, zhi) (a cross-section), or := species p is `only` (only < 0: all). */
void an_keep_slab(const float *pos, long long n, double zlo, double zhi, unsigned char *keep);
void an_keep_species(const int *species, long long n, int only, unsigned char *keep);
/* render: per species, of the particles drawn (keep; NULL all) in the
 * camera's rectangle of the image: drawn[c], seen[c] (own at least one
 * pixel) and pix[c] (pixels owned). Arrays of AN_MAX_SPECIES. */
void an_visible_counts(const an_image *im, const an_camera *cam, const int *species, long long n,
                       const unsigned char *keep, long long drawn[], long long seen[], long long pix[]);
/* render: pix[k * AN_MAX_SPECIES + c] := the pixels species c owns in axial
 * slice [k, k + 1) d, k < nz, of a top or bottom view (a pixel column
 * belongs to the slice of its centre). */
void an_axial_pixels(const an_image *im, const an_camera *cam, const int *species, int nz, long long *pix);

#endif
