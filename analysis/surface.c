/* surface: the axial distribution of one species against time as a 3-D
 * surface (the paper's Fig. 3): revolutions along x, axial position z along
 * y, the species' volume fraction phi = V_species / V_all of each slice as
 * the height and the colour. Profiles stream one at a time; the CSV has
 * every sample, the picture at most SURFACE_MAX_COLUMNS columns in time,
 * each the volume-weighted fraction over its run of successive samples (a
 * run of thousands of samples would otherwise draw sub-pixel facets). */
#include "analyze.h"
#include "compute.h"
#include "products.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SURFACE_MAX_COLUMNS 300

/* its --help: the product table's row (products.c) */
static const char *usage(void)
{
    return an_products[AN_P_SURFACE].usage;
}

/* --species is this command's own option: taken out of argv before the
 * shared parser sees the rest. */
static int take_species(int *argc, char **argv, const char **species)
{
    int n = 0;
    *species = NULL;
    for (int i = 0; i < *argc; i++) {
        if (!strcmp(argv[i], "--species")) {
            if (i + 1 >= *argc) {
                fprintf(stderr, "tumbler-analyze: --species needs a value\n%s", usage());
                return AN_USAGE;
            }
            *species = argv[++i];
            continue;
        }
        argv[n++] = argv[i];
    }
    *argc = n;
    return AN_OK;
}

static int species_index(const an_run *r, const char *name)
{
    for (int c = 0; c < r->nspecies; c++)
        if (!strcmp(r->species[c], name)) return c;
    fprintf(stderr, "tumbler-analyze: %s: no species \"%s\" in the run; it has", r->path, name);
    for (int c = 0; c < r->nspecies; c++) fprintf(stderr, " %s", r->species[c]);
    fprintf(stderr, "\n");
    return -1;
}

/* Colour map 1 for the fraction: dark violet (0) through blue and green to
 * yellow (1), monotonic in lightness, so height and colour read alike. The
 * species is in the title; its own colour (b red, ...) would leave too
 * little contrast between 0 and 1. */
static void surface_colours(void)
{
    static const PLFLT at[5] = {0, 0.25, 0.5, 0.75, 1};
    static const PLFLT red[5] = {68 / 255.0, 59 / 255.0, 33 / 255.0, 94 / 255.0, 253 / 255.0};
    static const PLFLT green[5] = {1 / 255.0, 82 / 255.0, 145 / 255.0, 201 / 255.0, 231 / 255.0};
    static const PLFLT blue[5] = {84 / 255.0, 139 / 255.0, 140 / 255.0, 98 / 255.0, 37 / 255.0};
    plscmap1n(256);
    plscmap1l(1, 5, at, red, green, blue, NULL);
}

/* An image colour bar (the gradient kind leaks a cairo pattern in PLplot's
 * cairo driver, which LeakSanitizer reports in the test build). */
static void surface_colour_bar(void)
{
    PLFLT w, h;
    PLINT label_opts[1] = {PL_COLORBAR_LABEL_RIGHT};
    const char *labels[1] = {"volume fraction"};
    const char *axis_opts[1] = {"bcvtm"};
    PLFLT ticks[1] = {0.2};
    PLINT sub_ticks[1] = {2};
    PLFLT levels[256];
    for (int i = 0; i < 256; i++) levels[i] = i / 255.0;
    PLINT n_values[1] = {256};
    const PLFLT *values[1] = {levels};
    plcol0(1);
    plcolorbar(&w, &h, PL_COLORBAR_IMAGE | PL_COLORBAR_BOUNDING_BOX, PL_POSITION_RIGHT | PL_POSITION_VIEWPORT,
               0.04, 0.0, 0.03, 0.6, 0, 1, 1, 0, 0, 1, 0.0, 1, label_opts, labels, 1, axis_opts, ticks, sub_ticks,
               n_values, values);
}

/* What the samples give: per picture column the summed volumes. */
typedef struct {
    int ncol;                 /* columns of the picture (at most SURFACE_MAX_COLUMNS) */
    long long present;        /* samples with a time */
    long long lost, missing;  /* samples without a time; with a time and no values */
    double *acc_sp, *acc_all; /* ncol x S: the species' and all volumes */
    double *rev_sum;          /* ncol */
    int *n;                   /* ncol: samples in each */
    int nx;                   /* the result: columns with samples, packed */
    double *rev, *phi;        /* nx; nx x S */
} surface_result;

/* Read and compute, streaming: each profile read, added to its column,
 * its CSV rows written. */
static int read_samples(const an_run *r, int sp, FILE *f, surface_result *res)
{
    int K = r->nspecies, S = r->nslices;
    double L = r->box[2] > 0 ? r->box[2] : S * r->slice_width;
    double *vol = malloc(sizeof *vol * (size_t)K * (size_t)S);
    if (!vol) return AN_IO;
    long long i = 0;
    int rc = AN_OK;
    for (long long t = 0; t < r->nprofiles; t++) {
        if (isnan(r->profile_time[t])) { res->lost++; continue; }   /* its segment file is gone */
        int got = an_run_profile(r, t, vol);
        if (got == AN_BAD_INPUT) { rc = got; break; }
        long long idx = i++;
        if (got == 1) { res->missing++; continue; }
        int col = an_surface_column(idx, res->present, res->ncol);
        double rev = an_run_rev(r, r->profile_time[t]);
        res->rev_sum[col] += rev;
        res->n[col]++;
        for (int k = 0; k < S; k++) {
            double sum = 0;
            for (int c = 0; c < K; c++) sum += vol[c * S + k];
            res->acc_sp[(size_t)col * S + k] += vol[sp * S + k];
            res->acc_all[(size_t)col * S + k] += sum;
            double lo, hi;
            an_axial_slice(L, r->slice_width, S, k, &lo, &hi);
            fprintf(f, "%.6f,%lld,%.6g,%.6g,", rev, r->profile_step[t], lo, hi);
            if (sum > 0) fprintf(f, "%.6f", vol[sp * S + k] / sum);
            fprintf(f, "\n");
        }
    }
    free(vol);
    return rc;
}

/* Draw, the picture. */
static int draw_png(const char *png, const an_run *r, const char *name, const surface_result *res)
{
    int S = r->nslices, nx = res->nx, rc;
    double L = r->box[2] > 0 ? r->box[2] : S * r->slice_width;
    PLFLT **zrow = malloc(sizeof *zrow * (size_t)nx);
    PLFLT *zmid = malloc(sizeof *zmid * (size_t)S);
    if (!zrow || !zmid) {
        fprintf(stderr, "tumbler-analyze: out of memory\n");
        free(zrow);
        free(zmid);
        return AN_IO;
    }
    for (int j = 0; j < nx; j++) zrow[j] = res->phi + (size_t)j * S;
    for (int k = 0; k < S; k++) {
        double lo, hi;
        an_axial_slice(L, r->slice_width, S, k, &lo, &hi);
        zmid[k] = 0.5 * (lo + hi);
    }
    if ((rc = an_plot_begin(png, 1200, 800))) {
        free(zrow);
        free(zmid);
        return rc;
    }
    surface_colours();
    plvpor(0.0, 0.86, 0.02, 0.92);
    plwind(-1.0, 1.0, -0.7, 1.15);
    plcol0(1);
    plw3d(1.0, 1.0, 0.8, res->rev[0], res->rev[nx - 1], 0, L, 0, 1, 35, 30);
    const char *revlab = r->omega > 0 ? "revolutions" : "time [MD units]";
    plbox3("bnstu", revlab, 0, 0, "bnstu", "axial position z [d]", 0, 0, "bcdmnstuv", "volume fraction", 0, 0);
    plsurf3d(res->rev, zmid, (const PLFLT *const *)zrow, nx, S, MAG_COLOR, NULL, 0);
    char title[160];
    snprintf(title, sizeof title, "axial distribution of %s against time (%lld samples)", name,
             res->present - res->missing);
    plcol0(1);
    plmtex("t", 1.0, 0.5, 0.5, title);
    plvpor(0.0, 0.86, 0.1, 0.9);
    surface_colour_bar();
    an_plot_end();
    free(zrow);
    free(zmid);
    return AN_OK;
}

int an_surface_main(int argc, char **argv)
{
    const char *name;
    int rc = take_species(&argc, argv, &name);
    if (rc) return rc;
    char dflt[128];
    snprintf(dflt, sizeof dflt, "surface-%s", name ? name : "");
    an_opts o;
    rc = an_parse(argc, argv, 0, usage(), dflt, &o);
    if (rc) return rc < 0 ? AN_OK : rc;
    if (!name) {
        fprintf(stderr, "tumbler-analyze: --species NAME is required\n%s", usage());
        return AN_USAGE;
    }
    char png[4200], csv[4200];
    if ((rc = an_out_paths(o.out, png, csv, sizeof png))) return rc;

    an_run r;
    if ((rc = an_run_open(&r, o.input))) return rc;
    surface_result res = {0};
    FILE *f = NULL;
    if ((rc = an_run_need_profiles(&r, "surface"))) goto out;
    int sp = species_index(&r, name);
    if (sp < 0) { rc = AN_BAD_INPUT; goto out; }

    int S = r.nslices;
    long long T = r.nprofiles;
    for (long long t = 0; t < T; t++)
        if (!isnan(r.profile_time[t])) res.present++;
    res.ncol = res.present < SURFACE_MAX_COLUMNS ? (int)res.present : SURFACE_MAX_COLUMNS;
    size_t nc = (size_t)(res.ncol ? res.ncol : 1);
    res.acc_sp = calloc(nc * (size_t)S, sizeof *res.acc_sp);
    res.acc_all = calloc(nc * (size_t)S, sizeof *res.acc_all);
    res.rev_sum = calloc(nc, sizeof *res.rev_sum);
    res.n = calloc(nc, sizeof *res.n);
    res.rev = malloc(sizeof *res.rev * nc);
    res.phi = malloc(sizeof *res.phi * nc * (size_t)S);
    if (!res.acc_sp || !res.acc_all || !res.rev_sum || !res.n || !res.rev || !res.phi) {
        fprintf(stderr, "tumbler-analyze: out of memory\n");
        rc = AN_IO;
        goto out;
    }
    if (!(f = fopen(csv, "w"))) { perror(csv); rc = AN_IO; goto out; }
    fprintf(f, "# tumbler-analyze surface: %s\n", r.path);
    fprintf(f, "# species %s: phi = V_%s / sum V per slice and sample (empty: no volume in the slice)\n", name, name);
    fprintf(f, "revolution [%s],step [1],z_lo [d],z_hi [d],phi_%s [1]\n", an_run_rev_unit(&r), name);
    if ((rc = read_samples(&r, sp, f, &res))) goto out;
    if (fclose(f) != 0) { f = NULL; perror(csv); rc = AN_IO; goto out; }
    f = NULL;
    if (res.lost + res.missing)
        fprintf(stderr, "tumbler-analyze: warning: %lld of %lld profiles are missing (segment files gone?): left out\n",
                res.lost + res.missing, T);

    res.nx = an_surface_columns(res.acc_sp, res.acc_all, res.rev_sum, res.n, res.ncol, S, res.rev, res.phi);
    if (res.nx < 2 || S < 2) {
        fprintf(stderr, "tumbler-analyze: %s: a surface needs at least 2 samples and 2 slices; the file has %d usable sample%s and %d slice%s\n",
                r.path, res.nx, res.nx == 1 ? "" : "s", S, S == 1 ? "" : "s");
        rc = AN_BAD_INPUT;
        goto out;
    }
    if ((rc = draw_png(png, &r, name, &res))) goto out;
    printf("surface: species %s, %lld samples (%d columns drawn) x %d slices, %s %g..%g\n", name,
           res.present - res.missing, res.nx, S, an_run_rev_unit(&r), res.rev[0], res.rev[res.nx - 1]);
    printf("wrote %s\nwrote %s\n", png, csv);

out:
    if (f) fclose(f);
    free(res.acc_sp);
    free(res.acc_all);
    free(res.rev_sum);
    free(res.n);
    free(res.rev);
    free(res.phi);
    an_run_close(&r);
    return rc;
}
