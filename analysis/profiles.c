/* profiles: axial volume fractions of each species in slices normal to the
 * axis, over N successive samples ending at revolution REV (MODEL.md; the
 * paper's Figs. 2, 6: ten configurations, one per revolution). The average
 * is volume-weighted: phi_c(k) = sum_t V_c(t,k) / sum_t sum_c' V_c'(t,k),
 * so the fractions of a slice sum to one. */
#include "analyze.h"
#include "products.h"

#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>

/* its --help: the product table's row (products.c) */
static const char *usage(void)
{
    return an_products[AN_P_PROFILES].usage;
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
    if ((rc = an_run_need_profiles(&r, "profiles"))) goto out_run;
    long long last, first = an_select(&r, r.profile_time, r.nprofiles, o.at, o.average, &last, "profile");
    if (first < 0) { rc = AN_BAD_INPUT; goto out_run; }

    int K = r.nspecies, S = r.nslices;
    double *vol = malloc(sizeof *vol * (size_t)K * (size_t)S);
    double *acc = calloc((size_t)K * (size_t)S, sizeof *acc);
    double *phi = malloc(sizeof *phi * (size_t)K * (size_t)S);
    double *z = malloc(sizeof *z * (size_t)S);
    char *keep = malloc((size_t)S);
    FILE *f = NULL;
    if (!vol || !acc || !phi || !z || !keep) { rc = AN_IO; goto out; }
    int used = 0;
    for (long long t = first; t <= last; t++) {
        int got = an_run_profile(&r, t, vol);
        if (got == AN_BAD_INPUT) { rc = got; goto out; }
        if (got == 1) {
            fprintf(stderr, "tumbler-analyze: warning: profile at step %lld is missing: left out\n", r.profile_step[t]);
            continue;
        }
        for (int i = 0; i < K * S; i++) acc[i] += vol[i];
        used++;
    }
    if (used == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every profile in revolutions %g..%g is missing\n", r.path,
                an_run_rev(&r, r.profile_time[first]), an_run_rev(&r, r.profile_time[last]));
        rc = AN_BAD_INPUT;
        goto out;
    }
    if (used < o.average)
        fprintf(stderr, "tumbler-analyze: warning: averaging %d samples, not %d\n", used, o.average);
    double r0 = an_run_rev(&r, r.profile_time[first]), r1 = an_run_rev(&r, r.profile_time[last]);

    if (!(f = fopen(csv, "w"))) { perror(csv); rc = AN_IO; goto out; }
    fprintf(f, "# tumbler-analyze profiles: %s\n", r.path);
    fprintf(f, "# %d samples, revolutions %g..%g (steps %lld..%lld); phi_X = sum_t V_X / sum_t sum_species V\n",
            used, r0, r1, r.profile_step[first], r.profile_step[last]);
    fprintf(f, "# sparse: 1 where the slice's solid volume summed over the samples is under %g d^3 (sampling noise "
               "1/sqrt(V) over 0.1): left out of the plot\n", AN_MIN_SLICE_VOLUME);
    fprintf(f, "z_lo [d],z_hi [d],z_mid [d]");
    for (int c = 0; c < K; c++) fprintf(f, ",phi_%s [1]", r.species[c]);
    fprintf(f, ",volume [d^3],sparse [1]\n");
    int nsparse = 0;
    double L = r.box[2] > 0 ? r.box[2] : S * r.slice_width;
    for (int k = 0; k < S; k++) {
        double lo = k * r.slice_width, hi = k == S - 1 ? L : (k + 1) * r.slice_width;
        if (hi > L) hi = L;
        z[k] = 0.5 * (lo + hi);
        double sum = 0;
        for (int c = 0; c < K; c++) sum += acc[c * S + k];
        fprintf(f, "%.6g,%.6g,%.6g", lo, hi, z[k]);
        for (int c = 0; c < K; c++) {
            phi[c * S + k] = sum > 0 ? acc[c * S + k] / sum : 0;
            if (sum > 0) fprintf(f, ",%.6f", phi[c * S + k]);
            else fprintf(f, ",");
        }
        keep[k] = sum >= AN_MIN_SLICE_VOLUME;
        nsparse += !keep[k];
        fprintf(f, ",%.6g,%d\n", sum / used, !keep[k]);
    }
    if (fclose(f) != 0) { f = NULL; perror(csv); rc = AN_IO; goto out; }
    f = NULL;

    if ((rc = an_plot_begin(png, 1000, 600))) goto out;
    an_plot_species_colours(&r);
    plvpor(AN_VP_XMIN, AN_VP_XMAX, AN_VP_YMIN, AN_VP_YMAX);
    plwind(0, L, 0, 1.02);
    plcol0(1);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    char title[128];
    snprintf(title, sizeof title, "axial volume fractions, %s %g..%g (%d samples)",
             an_run_rev_unit(&r), r0, r1, used);
    pllab("axial position z [d]", "volume fraction", title);
    plwidth(2);
    for (int c = 0; c < K; c++) {
        plcol0(2 + c);
        an_plot_kept_line(S, z, phi + (size_t)c * S, keep);
    }
    plwidth(1);
    an_plot_legend(&r, 0);
    an_plot_end();
    printf("profiles: %d samples, %s %g..%g: %s, %s\n", used, an_run_rev_unit(&r), r0, r1, png, csv);
    if (nsparse)
        printf("profiles: %d slices with under %g d^3 of solid over the samples: marked sparse, not plotted\n",
               nsparse, AN_MIN_SLICE_VOLUME);
    printf("wrote %s\nwrote %s\n", png, csv);

out:
    if (f) fclose(f);
    free(vol);
    free(acc);
    free(phi);
    free(z);
    free(keep);
out_run:
    an_run_close(&r);
    return rc;
}
