/* health: the run's own record of whether it can be trusted, one row per
 * revolution (observables/{energy_residual,max_overlap,pair_contacts,
 * wall_contacts}, docs/output.md): OUT.csv with every row, OUT.png with
 * the three series against revolutions, and on stdout a verdict against
 * the engine's guards (health.h) and a table of the revolutions. */
#include "health.h"

#include "analyze.h"
#include "products.h"

#include <hdf5.h>
#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Rows printed on stdout at most (every row is in the CSV). */
#define HEALTH_TABLE_ROWS 24

static const char *usage(void)
{
    return an_products[AN_P_HEALTH].usage;
}

enum { S_RESIDUAL, S_OVERLAP, S_PAIR, S_WALL, NSERIES };
static const char *const series_name[NSERIES] = {"energy_residual", "max_overlap", "pair_contacts", "wall_contacts"};

typedef struct {
    long long n;
    double *time, *v[NSERIES];   /* n each; NaN: a sample its segment lost */
    long long *step;
} health_series;

/* observables/NAME/{what} as n doubles (int64 converted); NULL with a
 * message if absent or of another length. */
static double *read_1d(hid_t f, const char *file, const char *name, const char *what, long long *n, hid_t type)
{
    char path[128];
    snprintf(path, sizeof path, "observables/%s/%s", name, what);
    double *buf = NULL;
    hsize_t len = 0;
    int ok = 0;
    H5E_BEGIN_TRY {
        hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
        hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
        if (fs >= 0 && H5Sget_simple_extent_ndims(fs) == 1) {
            H5Sget_simple_extent_dims(fs, &len, NULL);
            if (*n < 0 || (long long)len == *n) {
                buf = malloc(sizeof(double) * (len ? len : 1));
                ok = buf && (len == 0 || H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
            }
        }
        if (fs >= 0) H5Sclose(fs);
        if (d >= 0) H5Dclose(d);
    } H5E_END_TRY;
    if (!ok) {
        if (*n >= 0 && len > 0 && (long long)len != *n)
            fprintf(stderr, "tumbler-analyze: %s: /%s has %llu samples, /observables/%s/time %lld\n", file, path,
                    (unsigned long long)len, series_name[S_RESIDUAL], *n);
        else
            fprintf(stderr, "tumbler-analyze: %s: health needs /%s (the per-revolution scalars the engine "
                    "records, docs/output.md); it is missing or unreadable\n", file, path);
        free(buf);
        return NULL;
    }
    *n = (long long)len;
    return buf;
}

static int read_series(const an_run *r, health_series *s)
{
    hid_t f = (hid_t)r->file;
    s->n = -1;
    if (!(s->time = read_1d(f, r->path, series_name[S_RESIDUAL], "time", &s->n, H5T_NATIVE_DOUBLE))) return AN_BAD_INPUT;
    double *step = read_1d(f, r->path, series_name[S_RESIDUAL], "step", &s->n, H5T_NATIVE_DOUBLE);
    if (!step) return AN_BAD_INPUT;
    s->step = malloc(sizeof *s->step * (size_t)(s->n ? s->n : 1));
    for (long long i = 0; s->step && i < s->n; i++) s->step[i] = isfinite(step[i]) ? llround(step[i]) : -1;
    free(step);
    if (!s->step) return AN_IO;
    for (int k = 0; k < NSERIES; k++)
        if (!(s->v[k] = read_1d(f, r->path, series_name[k], "value", &s->n, H5T_NATIVE_DOUBLE))) return AN_BAD_INPUT;
    if (s->n == 0) {
        fprintf(stderr, "tumbler-analyze: %s: /observables/%s has no sample yet (has the run advanced a "
                "revolution?)\n", r->path, series_name[S_RESIDUAL]);
        return AN_BAD_INPUT;
    }
    return AN_OK;
}

static void free_series(health_series *s)
{
    free(s->time);
    free(s->step);
    for (int k = 0; k < NSERIES; k++) free(s->v[k]);
}

/* The extreme of series k (largest |value| for the residual, largest value
 * else) and its index; -1 if every sample is missing. */
static long long extreme(const health_series *s, int k, double *val)
{
    long long at = -1;
    for (long long i = 0; i < s->n; i++) {
        double v = s->v[k][i];
        if (isnan(v) || isnan(s->time[i])) continue;
        double key = k == S_RESIDUAL ? fabs(v) : v;
        if (at < 0 || key > (k == S_RESIDUAL ? fabs(*val) : *val)) { at = i; *val = v; }
    }
    return at;
}

static void range(const health_series *s, int k, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (long long i = 0; i < s->n; i++)
        if (!isnan(s->v[k][i]) && !isnan(s->time[i])) {
            if (s->v[k][i] < *lo) *lo = s->v[k][i];
            if (s->v[k][i] > *hi) *hi = s->v[k][i];
        }
}

/* One panel: series k (and k2 >= 0 beside it) against revolutions, with a
 * dashed limit line at each of lim[0..nlim-1] inside the range. */
static void panel(const health_series *s, const double *rev, double ymin, double ymax, int k, int k2,
                  const char *ylab, const double *lim, int nlim, int xlabels)
{
    double x0 = INFINITY, x1 = -INFINITY, lo, hi;
    for (long long i = 0; i < s->n; i++)
        if (!isnan(rev[i])) { x0 = fmin(x0, rev[i]); x1 = fmax(x1, rev[i]); }
    if (!(x1 > x0)) { x0 -= 0.5; x1 += 0.5; }
    range(s, k, &lo, &hi);
    if (k2 >= 0) {
        double l2, h2;
        range(s, k2, &l2, &h2);
        lo = fmin(lo, l2);
        hi = fmax(hi, h2);
    }
    if (k == S_RESIDUAL) { double m = fmax(fabs(lo), fabs(hi)); lo = -m; hi = m; }
    else lo = fmin(lo, 0);
    if (!(hi > lo)) hi = lo + 1;
    double pad = 0.08 * (hi - lo);
    plvpor(AN_VP_XMIN, AN_VP_XMAX, ymin, ymax);
    plwind(x0, x1, lo - (k == S_RESIDUAL ? pad : 0), hi + pad);
    plcol0(1);
    plbox(xlabels ? "bcnst" : "bcst", 0, 0, "bcnstv", 0, 0);
    plmtex("l", 4.5, 0.5, 0.5, ylab);
    for (int j = 0; j < nlim; j++)
        if (lim[j] > lo - pad && lim[j] < hi + pad) {
            double lx[2] = {x0, x1}, ly[2] = {lim[j], lim[j]};
            pllsty(2);
            plline(2, lx, ly);
            pllsty(1);
        }
    for (int kk = 0; kk < 2; kk++) {
        int which = kk ? k2 : k;
        if (which < 0) continue;
        plcol0(2 + kk);
        plwidth(2);
        char *keep = malloc((size_t)(s->n ? s->n : 1));
        for (long long i = 0; keep && i < s->n; i++) keep[i] = !isnan(rev[i]) && !isnan(s->v[which][i]);
        if (keep) an_plot_kept_line((int)s->n, rev, s->v[which], keep);
        free(keep);
        plwidth(1);
    }
}

static int draw_png(const char *png, const an_run *r, const health_series *s, const double *rev)
{
    int rc = an_plot_begin(png, 1200, 900);
    if (rc) return rc;
    plscol0(2, 0, 0, 0);        /* the series black, the wall contacts grey */
    plscol0(3, 140, 140, 140);
    double rlim[2] = {-AN_HEALTH_RESIDUAL_OK, AN_HEALTH_RESIDUAL_OK};
    double olim[2] = {AN_HEALTH_OVERLAP_OK, AN_GUARD_OVERLAP};
    double gap = 0.03, h = (AN_VP_YMAX - AN_VP_YMIN - 2 * gap) / 3;
    panel(s, rev, AN_VP_YMAX - h, AN_VP_YMAX, S_RESIDUAL, -1, "residual [N m g D]", rlim, 2, 0);
    plcol0(1);
    plmtex("t", 1.5, 0.5, 0.5, "run health per revolution (dashed: the verdict's limits; contacts: black pair, grey wall)");
    panel(s, rev, AN_VP_YMAX - 2 * h - gap, AN_VP_YMAX - h - gap, S_OVERLAP, -1, "largest overlap [d]", olim, 2, 0);
    panel(s, rev, AN_VP_YMIN, AN_VP_YMIN + h, S_PAIR, S_WALL, "contacts", NULL, 0, 1);
    plcol0(1);
    plmtex("b", 3.0, 0.5, 0.5, r->omega > 0 ? "revolutions" : "time [MD units]");
    an_plot_end();
    return AN_OK;
}

static const char *grade(double v, double ok, double limit)
{
    return !(fabs(v) < limit) ? "BEYOND THE GUARD'S LIMIT" : fabs(v) < ok ? "ok" : "large";
}

int an_health_main(int argc, char **argv)
{
    an_opts o;
    int rc = an_parse(argc, argv, 0, usage(), "health", &o);
    if (rc) return rc < 0 ? AN_OK : rc;
    char png[4200], csv[4200];
    if ((rc = an_out_paths(o.out, png, csv, sizeof png))) return rc;
    an_run r;
    if ((rc = an_run_open(&r, o.input))) return rc;
    health_series s = {0};
    double *rev = NULL;
    FILE *f = NULL;
    if ((rc = read_series(&r, &s))) goto out;
    if (!(rev = malloc(sizeof *rev * (size_t)s.n))) { rc = AN_IO; goto out; }
    for (long long i = 0; i < s.n; i++) rev[i] = isnan(s.time[i]) ? NAN : an_run_rev(&r, s.time[i]);

    const char *unit = an_run_rev_unit(&r);
    if (!(f = fopen(csv, "w"))) { perror(csv); rc = AN_IO; goto out; }
    fprintf(f, "# tumbler-analyze health: %s\n", r.path);
    fprintf(f, "# one row per recorded scalar sample (each revolution end); empty: the sample is missing\n");
    fprintf(f, "revolution [%s],step [1],energy_residual [N m g D],max_overlap [d],pair_contacts [1],"
               "wall_contacts [1]\n", unit);
    for (long long i = 0; i < s.n; i++) {
        if (isnan(rev[i])) fprintf(f, ",");
        else fprintf(f, "%.10g,", rev[i]);
        fprintf(f, "%lld", s.step[i]);
        for (int k = 0; k < NSERIES; k++) {
            if (isnan(s.v[k][i])) fputc(',', f);
            else if (k >= S_PAIR) fprintf(f, ",%.0f", s.v[k][i]);
            else fprintf(f, ",%.10g", s.v[k][i]);
        }
        fputc('\n', f);
    }
    if (fclose(f) != 0) { f = NULL; perror(csv); rc = AN_IO; goto out; }
    f = NULL;

    double res = 0, ov = 0, plo, phi, wlo, whi;
    long long ires = extreme(&s, S_RESIDUAL, &res), iov = extreme(&s, S_OVERLAP, &ov);
    if (ires < 0 || iov < 0) {
        fprintf(stderr, "tumbler-analyze: %s: every scalar sample is missing (segment files gone?)\n", r.path);
        rc = AN_BAD_INPUT;
        goto out;
    }
    range(&s, S_PAIR, &plo, &phi);
    range(&s, S_WALL, &wlo, &whi);
    if ((rc = draw_png(png, &r, &s, rev))) goto out;

    const char *gr = grade(res, AN_HEALTH_RESIDUAL_OK, AN_GUARD_RESIDUAL);
    const char *go = grade(ov, AN_HEALTH_OVERLAP_OK, AN_GUARD_OVERLAP);
    int good = !strcmp(gr, "ok") && !strcmp(go, "ok");
    printf("health: %s: energy residual %s, largest overlap %s over %lld revolution%s\n",
           good ? "ok" : "WARNING", gr, go, s.n, s.n == 1 ? "" : "s");
    printf("health: energy residual: largest |residual| %.4g (of N m g D) at %s %.6g; ok below %.2g (the "
           "stress matrix's stable runs), the blow-up guard trips at %.2g over 1000 steps\n",
           res, unit, rev[ires], AN_HEALTH_RESIDUAL_OK, AN_GUARD_RESIDUAL);
    printf("health: largest overlap %.4g d at %s %.6g; ok below %.2g d (half the blow-up guard's %.2g d)\n",
           ov, unit, rev[iov], AN_HEALTH_OVERLAP_OK, AN_GUARD_OVERLAP);
    printf("health: contacts per sample: pair %.0f..%.0f, wall %.0f..%.0f\n", plo, phi, wlo, whi);
    long long every = s.n > HEALTH_TABLE_ROWS ? (s.n + HEALTH_TABLE_ROWS - 1) / HEALTH_TABLE_ROWS : 1;
    printf("%12s %10s %12s %10s %8s %8s%s\n", unit, "step", "residual", "overlap/d", "pair", "wall",
           every > 1 ? "   (every row in the CSV)" : "");
    for (long long i = 0; i < s.n; i++) {
        if (i % every && i != s.n - 1) continue;
        printf("%12.6g %10lld %12.4g %10.4g %8.0f %8.0f\n", rev[i], s.step[i], s.v[S_RESIDUAL][i], s.v[S_OVERLAP][i],
               s.v[S_PAIR][i], s.v[S_WALL][i]);
    }
    printf("wrote %s\nwrote %s\n", png, csv);
out:
    if (f) fclose(f);
    free(rev);
    free_series(&s);
    an_run_close(&r);
    return rc;
}
