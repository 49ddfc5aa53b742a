/* radial: radial segregation in slices parallel to the free surface
 * (MODEL.md; the paper's Figs. 4, 9, after Rapaport 2007). For each frame:
 *   1. the free surface, in the cross-section (all particles projected
 *      along the axis z): in bins of x, the height of the highest sphere
 *      top, y + d/2;
 *   2. its slope: a least-squares line through the bins in the inner 2/3
 *      of the bed's x span, away from the curved wall; theta = atan(slope)
 *      is the dynamic angle of repose;
 *   3. slices parallel to that line, by the signed distance from the axis
 *      u = -x sin(theta) + y cos(theta) (the axis is the origin), width W,
 *      over the region of the fit's width along the surface; each sphere's
 *      exact volume in each slab (as the axial profiles) counts.
 * Volumes are summed over N frames ending at REV (volume-weighted, as
 * profiles.c). Frames stream one at a time. */
#include "analyze.h"
#include "compute.h"
#include "products.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>

/* its --help: the product table's row (products.c) */
static const char *usage(void)
{
    return an_products[AN_P_RADIAL].usage;
}

#define MAX_ANGLES 64   /* the frames whose angle the CSV lists */

/* What the window's frames give. */
typedef struct {
    an_radial_grid grid;
    double *acc;              /* K x nk summed volumes; NULL until the first frame */
    int used;                 /* frames used */
    double ang_sum, ang_sq;   /* of the angles in degrees */
    struct { long long step; double rev, deg; } angles[MAX_ANGLES];
    int nang;
    /* the result: the occupied slices i0 .. i0 + ns - 1 of the grid */
    int i0, ns, nsparse;
    double mean, sd;
    double *phi, *sum, *u;    /* K x ns, ns, ns */
    char *keep;
} radial_result;

/* Compute, one frame: the surface fit, its angle, the frame's volumes
 * added in the slices parallel to it. */
static int compute_frame(const an_run *r, const float *pos, double dmax, double width, long long t,
                         radial_result *res)
{
    double slope, c0, xa, xb;
    if (an_surface_fit(pos, r->diameter, r->nparticles, dmax, &slope, &c0, &xa, &xb)) {
        fprintf(stderr, "tumbler-analyze: %s: frame at step %lld: too few particles to fit a free surface\n",
                r->path, r->frame_step[t]);
        return AN_BAD_INPUT;
    }
    if (!res->acc) {   /* the slices: over the bed's reach from the axis */
        an_radial_grid_of(pos, r->diameter, r->nparticles, r->box[0], dmax, width, &res->grid);
        res->acc = calloc((size_t)r->nspecies * (size_t)res->grid.nk, sizeof *res->acc);
        if (!res->acc) return AN_IO;
    }
    an_radial_accumulate(pos, r->diameter, r->species_of, r->nparticles, slope, c0, xa, xb, &res->grid, res->acc);
    double deg = atan(slope) * 180 / M_PI;
    if (res->nang < MAX_ANGLES) {
        res->angles[res->nang].step = r->frame_step[t];
        res->angles[res->nang].rev = an_run_rev(r, r->frame_time[t]);
        res->angles[res->nang++].deg = deg;
    }
    res->ang_sum += deg;
    res->ang_sq += deg * deg;
    res->used++;
    return AN_OK;
}

/* Read and compute: the frames first..last, one at a time. */
static int read_frames(const an_run *r, long long first, long long last, double width, radial_result *res)
{
    long long N = r->nparticles;
    double dmax = 0;
    for (long long p = 0; p < N; p++)
        if (r->diameter[p] > dmax) dmax = r->diameter[p];
    float *pos = malloc(sizeof *pos * 3 * (size_t)N);
    if (!pos) return AN_IO;
    int rc = AN_OK;
    for (long long t = first; t <= last && !rc; t++) {
        int got = an_run_frame(r, t, pos);
        if (got == AN_BAD_INPUT) rc = got;
        else if (got == 1)
            fprintf(stderr, "tumbler-analyze: warning: frame at step %lld is missing: left out\n", r->frame_step[t]);
        else
            rc = compute_frame(r, pos, dmax, width, t, res);
    }
    free(pos);
    return rc;
}

/* Compute, the window: the occupied slices' fractions, the mean angle. */
static int compute_result(int K, radial_result *res)
{
    an_mean_sd(res->ang_sum, res->ang_sq, res->used, &res->mean, &res->sd);
    int i0, i1, nk = res->grid.nk;
    an_occupied(res->acc, K, nk, &i0, &i1);
    int ns = i1 - i0 + 1, n1 = ns > 0 ? ns : 1;
    double *packed = malloc(sizeof *packed * (size_t)K * (size_t)n1);
    res->phi = malloc(sizeof *res->phi * (size_t)K * (size_t)n1);
    res->sum = malloc(sizeof *res->sum * (size_t)n1);
    res->u = malloc(sizeof *res->u * (size_t)n1);
    res->keep = malloc((size_t)n1);
    if (!packed || !res->phi || !res->sum || !res->u || !res->keep) { free(packed); return AN_IO; }
    for (int c = 0; c < K; c++)
        for (int j = 0; j < ns; j++) packed[(size_t)c * ns + j] = res->acc[(size_t)c * nk + i0 + j];
    res->nsparse = an_fractions(packed, K, ns, AN_MIN_SLICE_VOLUME, res->phi, res->sum, res->keep);
    free(packed);
    double w = res->grid.width;
    for (int j = 0; j < ns; j++) res->u[j] = (i0 + j + res->grid.kmin) * w + 0.5 * w;
    res->i0 = i0;
    res->ns = ns;
    return AN_OK;
}

/* Draw: the CSV. */
static int write_csv(const char *csv, const an_run *r, long long first, long long last, const radial_result *res)
{
    int K = r->nspecies, ns = res->ns;
    double w = res->grid.width, r0 = an_run_rev(r, r->frame_time[first]), r1 = an_run_rev(r, r->frame_time[last]);
    FILE *f = fopen(csv, "w");
    if (!f) { perror(csv); return AN_IO; }
    fprintf(f, "# tumbler-analyze radial: %s\n", r->path);
    fprintf(f, "# %d frames, %s %g..%g (steps %lld..%lld); slices parallel to the free surface, u = distance from the axis along its normal\n",
            res->used, an_run_rev_unit(r), r0, r1, r->frame_step[first], r->frame_step[last]);
    fprintf(f, "# dynamic angle of repose [deg]: %.4f (sd %.4f over frames; signed: atan of the fitted slope dy/dx)\n",
            res->mean, res->sd);
    for (int i = 0; i < res->nang; i++)
        fprintf(f, "# frame at step %lld (%s %.4f): angle [deg] %.4f\n", res->angles[i].step, an_run_rev_unit(r),
                res->angles[i].rev, res->angles[i].deg);
    fprintf(f, "# sparse: 1 where the slice's solid volume summed over the frames is under %g d^3 (sampling noise "
               "1/sqrt(V) over 0.1): left out of the plot\n", AN_MIN_SLICE_VOLUME);
    fprintf(f, "u_lo [d],u_hi [d],u_mid [d]");
    for (int c = 0; c < K; c++) fprintf(f, ",phi_%s [1]", r->species[c]);
    fprintf(f, ",volume [d^3],sparse [1]\n");
    for (int j = 0; j < ns; j++) {
        double lo = (res->i0 + j + res->grid.kmin) * w, hi = lo + w, s = res->sum[j];
        fprintf(f, "%.6g,%.6g,%.6g", lo, hi, res->u[j]);
        for (int c = 0; c < K; c++) {
            if (s > 0) fprintf(f, ",%.6f", res->phi[(size_t)c * ns + j]);
            else fprintf(f, ",");
        }
        fprintf(f, ",%.6g,%d\n", s / res->used, !res->keep[j]);
    }
    if (fclose(f) != 0) { perror(csv); return AN_IO; }
    return AN_OK;
}

/* Draw: the plot (two slices at least). */
static int draw_png(const char *png, const an_run *r, double r0, double r1, const radial_result *res)
{
    int K = r->nspecies, ns = res->ns, rc;
    double w = res->grid.width;
    if ((rc = an_plot_begin(png, 1000, 600))) return rc;
    an_plot_species_colours(r);
    plvpor(AN_VP_XMIN, AN_VP_XMAX, AN_VP_YMIN, AN_VP_YMAX);
    plwind(res->u[0] - 0.5 * w, res->u[ns - 1] + 0.5 * w, 0, 1.02);
    plcol0(1);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    char title[160];
    snprintf(title, sizeof title, "slices parallel to the free surface, %s %g..%g (%d frames), angle %.2f#uo#d",
             an_run_rev_unit(r), r0, r1, res->used, res->mean);
    pllab("distance from the axis, normal to the free surface [d]", "volume fraction", title);
    plwidth(2);
    for (int c = 0; c < K; c++) {
        plcol0(2 + c);
        an_plot_kept_line(ns, res->u, res->phi + (size_t)c * ns, res->keep);
    }
    plwidth(1);
    an_plot_legend(r, 0);
    an_plot_end();
    return AN_OK;
}

int an_radial_main(int argc, char **argv)
{
    an_opts o;
    int rc = an_parse(argc, argv, AN_OPT_AT | AN_OPT_AVERAGE | AN_OPT_SLICE, usage(), "radial", &o);
    if (rc) return rc < 0 ? AN_OK : rc;
    char png[4200], csv[4200];
    if ((rc = an_out_paths(o.out, png, csv, sizeof png))) return rc;

    an_run r;
    if ((rc = an_run_open(&r, o.input))) return rc;
    radial_result res = {0};
    long long last = 0, first = -1;
    if ((rc = an_run_need_frames(&r, "radial"))) goto out;
    first = an_select(&r, r.frame_time, r.nframes, o.at, o.average, &last, "frame");
    if (first < 0) { rc = AN_BAD_INPUT; goto out; }

    if ((rc = read_frames(&r, first, last, o.slice_width, &res))) goto out;
    if (res.used == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every frame in the window is missing\n", r.path);
        rc = AN_BAD_INPUT;
        goto out;
    }
    if (res.used < o.average)
        fprintf(stderr, "tumbler-analyze: warning: averaging %d frames, not %d\n", res.used, o.average);
    if ((rc = compute_result(r.nspecies, &res))) goto out;
    double r0 = an_run_rev(&r, r.frame_time[first]), r1 = an_run_rev(&r, r.frame_time[last]);
    if ((rc = write_csv(csv, &r, first, last, &res))) goto out;
    if (res.ns > 1 && (rc = draw_png(png, &r, r0, r1, &res))) goto out;

    printf("radial: %d frames, %s %g..%g: dynamic angle of repose %.3f deg (sd %.3f): %s, %s\n",
           res.used, an_run_rev_unit(&r), r0, r1, res.mean, res.sd, png, csv);
    if (res.nsparse)
        printf("radial: %d slices with under %g d^3 of solid over the frames: marked sparse, not plotted\n",
               res.nsparse, AN_MIN_SLICE_VOLUME);
    if (res.ns > 1) printf("wrote %s\n", png);
    printf("wrote %s\n", csv);

out:
    free(res.acc);
    free(res.phi);
    free(res.sum);
    free(res.u);
    free(res.keep);
    an_run_close(&r);
    return rc;
}
