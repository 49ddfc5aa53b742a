/* profiles: axial volume fractions of each species in slices normal to the
 * axis, over N successive samples ending at revolution REV (MODEL.md; the
 * paper's Figs. 2, 6: ten configurations, one per revolution). The average
 * is volume-weighted: phi_c(k) = sum_t V_c(t,k) / sum_t sum_c' V_c'(t,k),
 * so the fractions of a slice sum to one. */
#include "analyze.h"
#include "compute.h"
#include "products.h"

#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>

/* its --help: the product table's row (products.c) */
static const char *usage(void)
{
    return an_products[AN_P_PROFILES].usage;
}

typedef struct {
    double *acc;              /* K x S volumes summed over the window */
    int used;                 /* samples in the sum */
    double *phi, *sum;        /* K x S fractions; S slice totals */
    double *lo, *hi, *z;      /* S slice bounds and centres */
    char *keep;               /* S: not sparse */
    int nsparse;
} profiles_result;

/* Read: the window's profiles summed (missing ones left out, said so). */
static int read_window(const an_run *r, long long first, long long last, profiles_result *res)
{
    size_t n = (size_t)r->nspecies * (size_t)r->nslices;
    double *vol = malloc(sizeof *vol * n);
    if (!vol) return AN_IO;
    int rc = AN_OK;
    for (long long t = first; t <= last; t++) {
        int got = an_run_profile(r, t, vol);
        if (got == AN_BAD_INPUT) { rc = got; break; }
        if (got == 1) {
            fprintf(stderr, "tumbler-analyze: warning: profile at step %lld is missing: left out\n", r->profile_step[t]);
            continue;
        }
        for (size_t i = 0; i < n; i++) res->acc[i] += vol[i];
        res->used++;
    }
    free(vol);
    return rc;
}

/* Compute: the fractions and the slices' extents. */
static void compute(const an_run *r, profiles_result *res)
{
    int S = r->nslices;
    double L = r->box[2] > 0 ? r->box[2] : S * r->slice_width;
    res->nsparse = an_fractions(res->acc, r->nspecies, S, AN_MIN_SLICE_VOLUME, res->phi, res->sum, res->keep);
    for (int k = 0; k < S; k++) {
        an_axial_slice(L, r->slice_width, S, k, &res->lo[k], &res->hi[k]);
        res->z[k] = 0.5 * (res->lo[k] + res->hi[k]);
    }
}

/* Draw: the CSV. */
static int write_csv(const char *csv, const an_run *r, long long first, long long last, double r0, double r1,
                     const profiles_result *res)
{
    int K = r->nspecies, S = r->nslices;
    FILE *f = fopen(csv, "w");
    if (!f) { perror(csv); return AN_IO; }
    fprintf(f, "# tumbler-analyze profiles: %s\n", r->path);
    fprintf(f, "# %d samples, revolutions %g..%g (steps %lld..%lld); phi_X = sum_t V_X / sum_t sum_species V\n",
            res->used, r0, r1, r->profile_step[first], r->profile_step[last]);
    fprintf(f, "# sparse: 1 where the slice's solid volume summed over the samples is under %g d^3 (sampling noise "
               "1/sqrt(V) over 0.1): left out of the plot\n", AN_MIN_SLICE_VOLUME);
    fprintf(f, "z_lo [d],z_hi [d],z_mid [d]");
    for (int c = 0; c < K; c++) fprintf(f, ",phi_%s [1]", r->species[c]);
    fprintf(f, ",volume [d^3],sparse [1]\n");
    for (int k = 0; k < S; k++) {
        fprintf(f, "%.6g,%.6g,%.6g", res->lo[k], res->hi[k], res->z[k]);
        for (int c = 0; c < K; c++) {
            if (res->sum[k] > 0) fprintf(f, ",%.6f", res->phi[c * S + k]);
            else fprintf(f, ",");
        }
        fprintf(f, ",%.6g,%d\n", res->sum[k] / res->used, !res->keep[k]);
    }
    if (fclose(f) != 0) { perror(csv); return AN_IO; }
    return AN_OK;
}

/* Draw: the plot. */
static int draw_png(const char *png, const an_run *r, double r0, double r1, const profiles_result *res)
{
    int K = r->nspecies, S = r->nslices, rc;
    double L = r->box[2] > 0 ? r->box[2] : S * r->slice_width;
    if ((rc = an_plot_begin(png, 1000, 600))) return rc;
    an_plot_species_colours(r);
    plvpor(AN_VP_XMIN, AN_VP_XMAX, AN_VP_YMIN, AN_VP_YMAX);
    plwind(0, L, 0, 1.02);
    plcol0(1);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    char title[128];
    snprintf(title, sizeof title, "axial volume fractions, %s %g..%g (%d samples)", an_run_rev_unit(r), r0, r1,
             res->used);
    pllab("axial position z [d]", "volume fraction", title);
    plwidth(2);
    for (int c = 0; c < K; c++) {
        plcol0(2 + c);
        an_plot_kept_line(S, res->z, res->phi + (size_t)c * S, res->keep);
    }
    plwidth(1);
    an_plot_legend(r, 0);
    an_plot_end();
    return AN_OK;
}

int an_profiles_main(int argc, char **argv)
{
    an_opts o;
    int rc = an_parse(argc, argv, AN_OPT_AT | AN_OPT_AVERAGE, usage(), "profiles", &o);
    if (rc) return rc < 0 ? AN_OK : rc;
    char png[4200], csv[4200];
    if ((rc = an_out_paths(o.out, png, csv, sizeof png))) return rc;

    an_run r;
    if ((rc = an_run_open(&r, o.input))) return rc;
    profiles_result res = {0};
    if ((rc = an_run_need_profiles(&r, "profiles"))) goto out;
    long long last, first = an_select(&r, r.profile_time, r.nprofiles, o.at, o.average, &last, "profile");
    if (first < 0) { rc = AN_BAD_INPUT; goto out; }

    size_t KS = (size_t)r.nspecies * (size_t)r.nslices, S = (size_t)r.nslices;
    res.acc = calloc(KS, sizeof *res.acc);
    res.phi = malloc(sizeof *res.phi * KS);
    res.sum = malloc(sizeof *res.sum * S);
    res.lo = malloc(sizeof *res.lo * S);
    res.hi = malloc(sizeof *res.hi * S);
    res.z = malloc(sizeof *res.z * S);
    res.keep = malloc(S);
    if (!res.acc || !res.phi || !res.sum || !res.lo || !res.hi || !res.z || !res.keep) { rc = AN_IO; goto out; }
    if ((rc = read_window(&r, first, last, &res))) goto out;
    if (res.used == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every profile in revolutions %g..%g is missing\n", r.path,
                an_run_rev(&r, r.profile_time[first]), an_run_rev(&r, r.profile_time[last]));
        rc = AN_BAD_INPUT;
        goto out;
    }
    if (res.used < o.average)
        fprintf(stderr, "tumbler-analyze: warning: averaging %d samples, not %d\n", res.used, o.average);
    double r0 = an_run_rev(&r, r.profile_time[first]), r1 = an_run_rev(&r, r.profile_time[last]);

    compute(&r, &res);
    if ((rc = write_csv(csv, &r, first, last, r0, r1, &res)) || (rc = draw_png(png, &r, r0, r1, &res))) goto out;
    printf("profiles: %d samples, %s %g..%g: %s, %s\n", res.used, an_run_rev_unit(&r), r0, r1, png, csv);
    if (res.nsparse)
        printf("profiles: %d slices with under %g d^3 of solid over the samples: marked sparse, not plotted\n",
               res.nsparse, AN_MIN_SLICE_VOLUME);
    printf("wrote %s\nwrote %s\n", png, csv);

out:
    free(res.acc);
    free(res.phi);
    free(res.sum);
    free(res.lo);
    free(res.hi);
    free(res.z);
    free(res.keep);
    an_run_close(&r);
    return rc;
}
