/* spacetime: the axial space-time plot (MODEL.md; the paper's Figs. 1, 5).
 * Time along x in revolutions, axial position along y; each cell is
 * coloured by the species with the largest solid volume in that slice at
 * that sample (the volume-weighted majority). Profiles stream one at a
 * time; only the majority (one byte per slice and sample) is kept. */
#include "analyze.h"
#include "products.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>

/* its --help: the product table's row (products.c) */
static const char *usage(void)
{
    return an_products[AN_P_SPACETIME].usage;
}

#define NO_DATA (-1)

/* Slice k's axial extent, [0, L] overall (the end slices' parts beyond the
 * plates, pressed-in spheres, are drawn inside them). */
static void slice_bounds(const an_run *r, int k, double *lo, double *hi)
{
    double L = r->box[2] > 0 ? r->box[2] : r->nslices * r->slice_width;
    *lo = k * r->slice_width;
    *hi = k == r->nslices - 1 ? L : (k + 1) * r->slice_width;
    if (*hi > L) *hi = L;
}

/* Column t spans (rev of sample t-1, rev of sample t]. */
static double column_left(const double *rev, long long T, long long t)
{
    if (t > 0) return rev[t - 1];
    double d = T > 1 ? rev[1] - rev[0] : 1.0;
    return rev[0] - d;
}

int an_spacetime_main(int argc, char **argv)
{
    an_opts o;
    int rc = an_parse(argc, argv, 0, usage(), "spacetime", &o);
    if (rc) return rc < 0 ? AN_OK : rc;
    char png[4200], csv[4200];
    if ((rc = an_out_paths(o.out, png, csv, sizeof png))) return rc;

    an_run r;
    if ((rc = an_run_open(&r, o.input))) return rc;
    if ((rc = an_run_need_profiles(&r, "spacetime"))) goto out_run;

    int K = r.nspecies, S = r.nslices;
    long long T = r.nprofiles;
    signed char *major = malloc((size_t)T * (size_t)S);
    double *vol = malloc(sizeof *vol * (size_t)K * (size_t)S);
    double *rev = malloc(sizeof *rev * (size_t)T);
    FILE *f = fopen(csv, "w");
    if (!major || !vol || !rev) {
        fprintf(stderr, "tumbler-analyze: out of memory\n");
        rc = AN_IO;
        goto out;
    }
    if (!f) {
        perror(csv);
        rc = AN_IO;
        goto out;
    }
    fprintf(f, "# tumbler-analyze spacetime: %s\n", r.path);
    fprintf(f, "# majority: the species with the largest solid volume in the slice; phi_X = V_X / sum V\n");
    fprintf(f, "revolution [%s],step [1],z_lo [d],z_hi [d],majority", an_run_rev_unit(&r));
    for (int c = 0; c < K; c++) fprintf(f, ",phi_%s [1]", r.species[c]);
    fprintf(f, "\n");

    long long missing = 0, lost = 0, n = 0;
    for (long long ts = 0; ts < T; ts++) {
        if (isnan(r.profile_time[ts])) {   /* its segment file is gone: no time, no values */
            lost++;
            continue;
        }
        long long t = n++;
        rev[t] = an_run_rev(&r, r.profile_time[ts]);
        int got = an_run_profile(&r, ts, vol);
        if (got == AN_BAD_INPUT) { rc = got; goto out; }
        if (got == 1) missing++;
        for (int k = 0; k < S; k++) {
            double sum = 0, best = -1;
            int m = NO_DATA;
            for (int c = 0; c < K; c++) {
                double v = vol[c * S + k];
                sum += v;
                if (got == AN_OK && v > best) { best = v; m = c; }
            }
            if (!(sum > 0)) m = NO_DATA;
            major[t * S + k] = (signed char)m;
            double lo, hi;
            slice_bounds(&r, k, &lo, &hi);
            fprintf(f, "%.6f,%lld,%.6g,%.6g,%s", rev[t], r.profile_step[ts], lo, hi,
                    m == NO_DATA ? "none" : r.species[m]);
            for (int c = 0; c < K; c++) {
                if (m == NO_DATA) fprintf(f, ",");
                else fprintf(f, ",%.6f", vol[c * S + k] / sum);
            }
            fprintf(f, "\n");
        }
    }
    if (fclose(f) != 0) {
        f = NULL;
        perror(csv);
        rc = AN_IO;
        goto out;
    }
    f = NULL;
    if (lost)
        fprintf(stderr, "tumbler-analyze: warning: %lld of %lld profiles are missing (segment files gone?): left out\n",
                lost, T);
    T = n;
    if (T == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every profile is missing (their segment files are gone)\n", r.path);
        rc = AN_BAD_INPUT;
        goto out;
    }
    if (missing)
        fprintf(stderr, "tumbler-analyze: warning: %lld of %lld profiles are missing (segment files gone?): drawn grey\n",
                missing, T);

    if ((rc = an_plot_begin(png, 1200, 600))) goto out;
    an_plot_species_colours(&r);
    double L = r.box[2] > 0 ? r.box[2] : S * r.slice_width;
    double x0 = column_left(rev, T, 0), x1 = rev[T - 1];
    plvpor(AN_VP_XMIN, AN_VP_XMAX, AN_VP_YMIN, AN_VP_YMAX);
    plwind(x0, x1, 0, L);
    for (long long t = 0; t < T; t++) {
        double xl = column_left(rev, T, t), xr = rev[t];
        for (int k = 0; k < S;) {         /* runs of one majority, one rectangle each */
            int m = major[t * S + k], j = k;
            while (j + 1 < S && major[t * S + j + 1] == m) j++;
            double lo, hi, lo2, hi2;
            slice_bounds(&r, k, &lo, &hi);
            slice_bounds(&r, j, &lo2, &hi2);
            PLFLT xs[4] = {xl, xr, xr, xl}, ys[4] = {lo, lo, hi2, hi2};
            plcol0(m == NO_DATA ? 15 : 2 + m);
            plfill(4, xs, ys);
            k = j + 1;
        }
    }
    plcol0(1);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    char xl[64];
    snprintf(xl, sizeof xl, r.omega > 0 ? "revolutions" : "time [MD units] (no omega in the file)");
    pllab(xl, "axial position z [d]", "axial space-time plot: majority species by volume");
    an_plot_legend(&r, 1);
    an_plot_end();
    printf("spacetime: %lld samples x %d slices, revolutions %g..%g: %s, %s\n", T, S, rev[0], rev[T - 1], png, csv);
    printf("wrote %s\nwrote %s\n", png, csv);

out:
    if (f) fclose(f);
    free(major);
    free(vol);
    free(rev);
out_run:
    an_run_close(&r);
    return rc;
}
