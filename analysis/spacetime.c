/* spacetime: the axial space-time plot (MODEL.md; the paper's Figs. 1, 5).
 * Time along x in revolutions, axial position along y; each cell is
 * coloured by the species with the largest solid volume in that slice at
 * that sample (the volume-weighted majority). Profiles stream one at a
 * time; only the majority (one byte per slice and sample) is kept. */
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
    return an_products[AN_P_SPACETIME].usage;
}

/* Slice k's axial extent, [0, L] overall (the end slices' parts beyond the
 * plates, pressed-in spheres, are drawn inside them). */
static void slice_bounds(const an_run *r, int k, double *lo, double *hi)
{
    double L = r->box[2] > 0 ? r->box[2] : r->nslices * r->slice_width;
    an_axial_slice(L, r->slice_width, r->nslices, k, lo, hi);
}

/* Column t spans (rev of sample t-1, rev of sample t]. */
static double column_left(const double *rev, long long T, long long t)
{
    if (t > 0) return rev[t - 1];
    double d = T > 1 ? rev[1] - rev[0] : 1.0;
    return rev[0] - d;
}

/* What the samples give: per drawn column its revolution and majorities. */
typedef struct {
    long long T;              /* columns (samples with a time) */
    double *rev;              /* T */
    signed char *major;       /* T x S */
    long long lost, missing;  /* samples without a time; with a time and no values */
} spacetime_result;

static void csv_head(FILE *f, const an_run *r)
{
    fprintf(f, "# tumbler-analyze spacetime: %s\n", r->path);
    fprintf(f, "# majority: the species with the largest solid volume in the slice; phi_X = V_X / sum V\n");
    fprintf(f, "revolution [%s],step [1],z_lo [d],z_hi [d],majority", an_run_rev_unit(r));
    for (int c = 0; c < r->nspecies; c++) fprintf(f, ",phi_%s [1]", r->species[c]);
    fprintf(f, "\n");
}

/* Draw, the CSV: sample ts's rows, one per slice. */
static void csv_sample(FILE *f, const an_run *r, long long ts, double rev, const double *vol,
                       const signed char *major, const double *sum)
{
    int K = r->nspecies, S = r->nslices;
    for (int k = 0; k < S; k++) {
        int m = major[k];
        double lo, hi;
        slice_bounds(r, k, &lo, &hi);
        fprintf(f, "%.6f,%lld,%.6g,%.6g,%s", rev, r->profile_step[ts], lo, hi,
                m == AN_NO_MAJORITY ? "none" : r->species[m]);
        for (int c = 0; c < K; c++) {
            if (m == AN_NO_MAJORITY) fprintf(f, ",");
            else fprintf(f, ",%.6f", vol[c * S + k] / sum[k]);
        }
        fprintf(f, "\n");
    }
}

/* Read and compute, streaming: each profile read, its majorities kept,
 * its CSV rows written. */
static int read_samples(const an_run *r, FILE *f, spacetime_result *res)
{
    int K = r->nspecies, S = r->nslices;
    double *vol = malloc(sizeof *vol * (size_t)K * (size_t)S), *sum = malloc(sizeof *sum * (size_t)S);
    int rc = AN_OK;
    if (!vol || !sum) {
        fprintf(stderr, "tumbler-analyze: out of memory\n");
        rc = AN_IO;
    }
    for (long long ts = 0; !rc && ts < r->nprofiles; ts++) {
        if (isnan(r->profile_time[ts])) {   /* its segment file is gone: no time, no values */
            res->lost++;
            continue;
        }
        long long t = res->T++;
        res->rev[t] = an_run_rev(r, r->profile_time[ts]);
        int got = an_run_profile(r, ts, vol);
        if (got == AN_BAD_INPUT) { rc = got; break; }
        if (got == 1) res->missing++;
        an_majority(vol, K, S, got == AN_OK, res->major + t * S, sum);
        csv_sample(f, r, ts, res->rev[t], vol, res->major + t * S, sum);
    }
    free(vol);
    free(sum);
    return rc;
}

/* Draw, the plot: a column per sample, a rectangle per run of one majority. */
static int draw_png(const char *png, const an_run *r, const spacetime_result *res)
{
    int S = r->nslices, rc;
    long long T = res->T;
    const double *rev = res->rev;
    if ((rc = an_plot_begin(png, 1200, 600))) return rc;
    an_plot_species_colours(r);
    double L = r->box[2] > 0 ? r->box[2] : S * r->slice_width;
    double x0 = column_left(rev, T, 0), x1 = rev[T - 1];
    plvpor(AN_VP_XMIN, AN_VP_XMAX, AN_VP_YMIN, AN_VP_YMAX);
    plwind(x0, x1, 0, L);
    for (long long t = 0; t < T; t++) {
        double xl = column_left(rev, T, t), xr = rev[t];
        const signed char *major = res->major + t * S;
        for (int k = 0; k < S;) {
            int m = major[k], j = k;
            while (j + 1 < S && major[j + 1] == m) j++;
            double lo, hi, lo2, hi2;
            slice_bounds(r, k, &lo, &hi);
            slice_bounds(r, j, &lo2, &hi2);
            PLFLT xs[4] = {xl, xr, xr, xl}, ys[4] = {lo, lo, hi2, hi2};
            plcol0(m == AN_NO_MAJORITY ? 15 : 2 + m);
            plfill(4, xs, ys);
            k = j + 1;
        }
    }
    plcol0(1);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    char xl[64];
    snprintf(xl, sizeof xl, r->omega > 0 ? "revolutions" : "time [MD units] (no omega in the file)");
    pllab(xl, "axial position z [d]", "axial space-time plot: majority species by volume");
    an_plot_legend(r, 1);
    an_plot_end();
    return AN_OK;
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
    spacetime_result res = {0};
    FILE *f = NULL;
    if ((rc = an_run_need_profiles(&r, "spacetime"))) goto out;
    long long T = r.nprofiles;
    res.major = malloc((size_t)T * (size_t)r.nslices);
    res.rev = malloc(sizeof *res.rev * (size_t)T);
    if (!res.major || !res.rev) {
        fprintf(stderr, "tumbler-analyze: out of memory\n");
        rc = AN_IO;
        goto out;
    }
    if (!(f = fopen(csv, "w"))) {
        perror(csv);
        rc = AN_IO;
        goto out;
    }
    csv_head(f, &r);
    if ((rc = read_samples(&r, f, &res))) goto out;
    if (fclose(f) != 0) {
        f = NULL;
        perror(csv);
        rc = AN_IO;
        goto out;
    }
    f = NULL;
    if (res.lost)
        fprintf(stderr, "tumbler-analyze: warning: %lld of %lld profiles are missing (segment files gone?): left out\n",
                res.lost, T);
    if (res.T == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every profile is missing (their segment files are gone)\n", r.path);
        rc = AN_BAD_INPUT;
        goto out;
    }
    if (res.missing)
        fprintf(stderr, "tumbler-analyze: warning: %lld of %lld profiles are missing (segment files gone?): drawn grey\n",
                res.missing, res.T);

    if ((rc = draw_png(png, &r, &res))) goto out;
    printf("spacetime: %lld samples x %d slices, revolutions %g..%g: %s, %s\n", res.T, r.nslices, res.rev[0],
           res.rev[res.T - 1], png, csv);
    printf("wrote %s\nwrote %s\n", png, csv);

out:
    if (f) fclose(f);
    free(res.major);
    free(res.rev);
    an_run_close(&r);
    return rc;
}
