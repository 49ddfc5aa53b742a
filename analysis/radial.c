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

int an_radial_main(int argc, char **argv)
{
    an_opts o;
    int rc = an_parse(argc, argv, AN_OPT_AT | AN_OPT_AVERAGE | AN_OPT_SLICE, usage(), "radial", &o);
    if (rc) return rc < 0 ? AN_OK : rc;
    char png[4200], csv[4200];
    if ((rc = an_out_paths(o.out, png, csv, sizeof png))) return rc;

    an_run r;
    if ((rc = an_run_open(&r, o.input))) return rc;
    if ((rc = an_run_need_frames(&r, "radial"))) goto out_run;
    long long last, first = an_select(&r, r.frame_time, r.nframes, o.at, o.average, &last, "frame");
    if (first < 0) { rc = AN_BAD_INPUT; goto out_run; }

    long long N = r.nparticles;
    int K = r.nspecies;
    double dmax = 0;
    for (long long p = 0; p < N; p++)
        if (r.diameter[p] > dmax) dmax = r.diameter[p];
    float *pos = malloc(sizeof *pos * 3 * (size_t)N);
    double w = o.slice_width;
    double *acc = NULL, *phi = NULL, *u = NULL;
    char *keep = NULL;
    int kmin = 0, nk = 0;
    FILE *f = NULL;
    if (!pos) { rc = AN_IO; goto out; }

    double ang_sum = 0, ang_sq = 0;
    struct { long long step; double rev, deg; } angles[64];
    int nang = 0;
    int used = 0;
    for (long long t = first; t <= last; t++) {
        int got = an_run_frame(&r, t, pos);
        if (got == AN_BAD_INPUT) { rc = got; goto out; }
        if (got == 1) {
            fprintf(stderr, "tumbler-analyze: warning: frame at step %lld is missing: left out\n", r.frame_step[t]);
            continue;
        }
        double slope, c0, xa, xb;
        if (an_surface_fit(pos, r.diameter, N, dmax, &slope, &c0, &xa, &xb)) {
            fprintf(stderr, "tumbler-analyze: %s: frame at step %lld: too few particles to fit a free surface\n",
                    r.path, r.frame_step[t]);
            rc = AN_BAD_INPUT;
            goto out;
        }
        double th = atan(slope), cs = cos(th), sn = sin(th);
        /* the region: the fit's x range, measured along the surface */
        double xm = 0.5 * (xa + xb), ym = slope * xm + c0;
        double vm = xm * cs + ym * sn, half = 0.5 * (xb - xa) / cs;
        if (!acc) {   /* slices k: u in [k w, (k+1) w), over the bed's reach from the axis */
            double reach = 0;
            for (long long p = 0; p < N; p++) {
                double d = hypot(pos[3 * p], pos[3 * p + 1]) + r.diameter[p];
                if (d > reach) reach = d;
            }
            if (r.box[0] > 0 && 0.5 * r.box[0] + dmax > reach) reach = 0.5 * r.box[0] + dmax;
            kmin = (int)floor(-reach / w) - 1;
            nk = (int)ceil(reach / w) + 1 - kmin;
            acc = calloc((size_t)K * (size_t)nk, sizeof *acc);
            if (!acc) { rc = AN_IO; goto out; }
        }
        for (long long p = 0; p < N; p++) {
            double x = pos[3 * p], y = pos[3 * p + 1], rad = 0.5 * r.diameter[p];
            if (fabs(x * cs + y * sn - vm) > half) continue;
            double up = -x * sn + y * cs;
            int k0 = (int)floor((up - rad) / w), k1 = (int)floor((up + rad) / w);
            for (int k = k0; k <= k1; k++) {
                int i = k - kmin;
                if (i < 0 || i >= nk) continue;
                acc[(size_t)r.species_of[p] * nk + i] += an_slab_volume(rad, k * w - up, (k + 1) * w - up);
            }
        }
        double deg = th * 180 / M_PI;
        if (nang < (int)(sizeof angles / sizeof angles[0])) {
            angles[nang].step = r.frame_step[t];
            angles[nang].rev = an_run_rev(&r, r.frame_time[t]);
            angles[nang++].deg = deg;
        }
        ang_sum += deg;
        ang_sq += deg * deg;
        used++;
    }
    if (used == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every frame in the window is missing\n", r.path);
        rc = AN_BAD_INPUT;
        goto out;
    }
    if (used < o.average)
        fprintf(stderr, "tumbler-analyze: warning: averaging %d frames, not %d\n", used, o.average);
    double mean = ang_sum / used;
    double sd = used > 1 ? sqrt(fmax(0, (ang_sq - used * mean * mean) / (used - 1))) : 0;
    double r0 = an_run_rev(&r, r.frame_time[first]), r1 = an_run_rev(&r, r.frame_time[last]);

    /* the occupied slices only */
    int i0 = nk, i1 = -1;
    for (int i = 0; i < nk; i++) {
        double s = 0;
        for (int c = 0; c < K; c++) s += acc[(size_t)c * nk + i];
        if (s > 0) {
            if (i < i0) i0 = i;
            i1 = i;
        }
    }
    int ns = i1 - i0 + 1;
    phi = malloc(sizeof *phi * (size_t)K * (size_t)(ns > 0 ? ns : 1));
    u = malloc(sizeof *u * (size_t)(ns > 0 ? ns : 1));
    keep = malloc((size_t)(ns > 0 ? ns : 1));
    if (!phi || !u || !keep) { rc = AN_IO; goto out; }
    if (!(f = fopen(csv, "w"))) { perror(csv); rc = AN_IO; goto out; }
    fprintf(f, "# tumbler-analyze radial: %s\n", r.path);
    fprintf(f, "# %d frames, %s %g..%g (steps %lld..%lld); slices parallel to the free surface, u = distance from the axis along its normal\n",
            used, an_run_rev_unit(&r), r0, r1, r.frame_step[first], r.frame_step[last]);
    fprintf(f, "# dynamic angle of repose [deg]: %.4f (sd %.4f over frames; signed: atan of the fitted slope dy/dx)\n", mean, sd);
    for (int i = 0; i < nang; i++)
        fprintf(f, "# frame at step %lld (%s %.4f): angle [deg] %.4f\n", angles[i].step, an_run_rev_unit(&r),
                angles[i].rev, angles[i].deg);
    fprintf(f, "# sparse: 1 where the slice's solid volume summed over the frames is under %g d^3 (sampling noise "
               "1/sqrt(V) over 0.1): left out of the plot\n", AN_MIN_SLICE_VOLUME);
    fprintf(f, "u_lo [d],u_hi [d],u_mid [d]");
    for (int c = 0; c < K; c++) fprintf(f, ",phi_%s [1]", r.species[c]);
    fprintf(f, ",volume [d^3],sparse [1]\n");
    int nsparse = 0;
    for (int j = 0; j < ns; j++) {
        int i = i0 + j;
        double lo = (i + kmin) * w, hi = lo + w, s = 0;
        u[j] = lo + 0.5 * w;
        for (int c = 0; c < K; c++) s += acc[(size_t)c * nk + i];
        fprintf(f, "%.6g,%.6g,%.6g", lo, hi, u[j]);
        for (int c = 0; c < K; c++) {
            phi[(size_t)c * ns + j] = s > 0 ? acc[(size_t)c * nk + i] / s : 0;
            if (s > 0) fprintf(f, ",%.6f", phi[(size_t)c * ns + j]);
            else fprintf(f, ",");
        }
        keep[j] = s >= AN_MIN_SLICE_VOLUME;
        nsparse += !keep[j];
        fprintf(f, ",%.6g,%d\n", s / used, !keep[j]);
    }
    if (fclose(f) != 0) { f = NULL; perror(csv); rc = AN_IO; goto out; }
    f = NULL;

    if (ns > 1) {
        if ((rc = an_plot_begin(png, 1000, 600))) goto out;
        an_plot_species_colours(&r);
        plvpor(AN_VP_XMIN, AN_VP_XMAX, AN_VP_YMIN, AN_VP_YMAX);
        plwind(u[0] - 0.5 * w, u[ns - 1] + 0.5 * w, 0, 1.02);
        plcol0(1);
        plbox("bcnst", 0, 0, "bcnstv", 0, 0);
        char title[160];
        snprintf(title, sizeof title, "slices parallel to the free surface, %s %g..%g (%d frames), angle %.2f#uo#d",
                 an_run_rev_unit(&r), r0, r1, used, mean);
        pllab("distance from the axis, normal to the free surface [d]", "volume fraction", title);
        plwidth(2);
        for (int c = 0; c < K; c++) {
            plcol0(2 + c);
            an_plot_kept_line(ns, u, phi + (size_t)c * ns, keep);
        }
        plwidth(1);
        an_plot_legend(&r, 0);
        an_plot_end();
    }
    printf("radial: %d frames, %s %g..%g: dynamic angle of repose %.3f deg (sd %.3f): %s, %s\n",
           used, an_run_rev_unit(&r), r0, r1, mean, sd, png, csv);
    if (nsparse)
        printf("radial: %d slices with under %g d^3 of solid over the frames: marked sparse, not plotted\n", nsparse,
               AN_MIN_SLICE_VOLUME);
    if (ns > 1) printf("wrote %s\n", png);
    printf("wrote %s\n", csv);

out:
    if (f) fclose(f);
    free(pos);
    free(acc);
    free(phi);
    free(u);
    free(keep);
out_run:
    an_run_close(&r);
    return rc;
}
