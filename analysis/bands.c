/* bands: the axial bands over time (species, extent, width), the band
 * count, and the merge events found automatically (band_track.c): when,
 * where, which bands merged and which vanished. */
#include "bands.h"

#include <errno.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "usage: tumbler-analyze bands INPUT [--contrast Z] [--species-threshold F] [--min-width W]\n"
    "                             [--min-life R] [--min-after R] [--gap R] [-o OUT]\n"
    "Axial bands at every profile (observables/axial_volume): runs of slices where one species\n"
    "exceeds the bed's mix most, runs narrower than W d absorbed (default 3); a run is a band\n"
    "if its species' fraction over it exceeds the bed's mix or its surroundings' by Z times\n"
    "the sampling noise 1/sqrt(V) of its solid volume V (default 3.5; 0: plain majority\n"
    "bands, a slice's majority needing a fraction >= F), else it is mixed bed. Bands are\n"
    "tracked by overlap; one unseen for at most --gap revolutions keeps its id (default 10).\n"
    "A merge event: two bands of one species become one as the bands between them vanish,\n"
    "one of which (or both merging ones) lived >= --min-life revolutions (default 10), for\n"
    "good: none comes back and the merged band stays whole across the gap for --min-after\n"
    "revolutions (default 10); counted once, at the last vanishing. Or an overgrow: a band\n"
    "that lived --min-life fades into the mixed bed for good and its neighbour of its species\n"
    "grows over the gap to within W of its place, staying there --min-after revolutions and\n"
    "never off it for longer than --gap after. A band that fades with no such neighbour is\n"
    "reported as a vanished band, not a merge.\n"
    "INPUT: a run folder (its records.h5, if any, then output/run.h5) or an H5MD file.\n"
    "Writes OUT.png (bands over time), OUT.csv (every band at every sample), OUT-events.csv\n"
    "(default bands.*).\n";

/* Options of this command and merge's: returns AN_OK, AN_USAGE; argv's
 * other arguments go to rest for the shared parser. */
int an_bands_parse(int argc, char **argv, const char *usage_text, an_band_opts *o, char **rest, int *nrest)
{
    an_band_opts_default(o);
    *nrest = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int thr = !strcmp(a, "--species-threshold"), mw = !strcmp(a, "--min-width"), ml = !strcmp(a, "--min-life"),
            ma = !strcmp(a, "--min-after"), ct = !strcmp(a, "--contrast"), gp = !strcmp(a, "--gap");
        if (!thr && !mw && !ml && !ma && !ct && !gp) {
            rest[(*nrest)++] = argv[i];
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "tumbler-analyze: %s needs a value\n%s", a, usage_text);
            return AN_USAGE;
        }
        const char *val = argv[++i];
        char *end;
        errno = 0;
        double x = strtod(val, &end);
        int ok = !errno && end != val && !*end;
        if (thr) { ok = ok && x >= 0 && x <= 1; o->threshold = x; }
        if (mw) { ok = ok && x >= 0 && x < 1e9; o->min_width = x; }
        if (ml) { ok = ok && x >= 0 && x < 1e9; o->min_life = x; }
        if (ma) { ok = ok && x >= 0 && x < 1e9; o->min_after = x; }
        if (ct) { ok = ok && x >= 0 && x < 1e6; o->contrast = x; }
        if (gp) { ok = ok && x >= 0 && x < 1e9; o->gap = x; }
        if (!ok) {
            fprintf(stderr, "tumbler-analyze: bad value for %s: %s\n%s", a, val, usage_text);
            return AN_USAGE;
        }
    }
    return AN_OK;
}

void an_bands_print_segregation(FILE *out, const an_run *r, const an_band_series *s, const an_band_opts *o)
{
    const an_band_sample *last = &s->samples[s->nsamples - 1];
    const char *sp = s->last_excess_species >= 0 ? r->species[s->last_excess_species] : "none";
    if (o->contrast > 0 && last->count == 0)
        fprintf(out, "bands: not yet segregated at %s %g: the largest species contrast along the axis is %s %+.3f "
                     "over the bed's or local mix (%.1f sigma of the sampling noise), under the %g sigma a band needs; "
                     "no band\n", an_run_rev_unit(r), last->rev, sp, s->last_excess, s->last_excess_sigma, o->contrast);
    else
        fprintf(out, "bands: segregation at %s %g: the largest species contrast along the axis is %s %+.3f over the "
                     "bed's or local mix (%.1f sigma of the sampling noise)\n", an_run_rev_unit(r), last->rev, sp,
                s->last_excess, s->last_excess_sigma);
}

static void print_event(FILE *out, const an_run *r, const an_band_series *s, const an_band_event *e)
{
    fprintf(out, "merge %d at %s %g (after %g), z %.4g: %s bands #%d and #%d became #%d", e->number,
            an_run_rev_unit(r), s->samples[e->after].rev, s->samples[e->before].rev, e->z, r->species[e->species],
            e->id_a, e->id_b, e->id_merged);
    if (e->kind == AN_MERGE_OVERGROW)
        fprintf(out, " (overgrow: #%d faded into the mixed bed after %s %g, #%d grew over the gap to its place)",
                e->id_merged == e->id_a ? e->id_b : e->id_a, an_run_rev_unit(r), s->samples[e->before].rev,
                e->id_merged);
    fprintf(out, "; vanished:");
    for (int v = 0; v < e->nvanished; v++) {
        const an_band *b = &s->vanished[e->vanished_first + v];
        fprintf(out, " %s #%d (z %.4g..%.4g)", r->species[b->species], b->id, b->z_lo, b->z_hi);
    }
    if (e->nvanished == 0) fprintf(out, " none (the gap was mixed bed)");
    fprintf(out, "\n");
}

static void print_gone(FILE *out, const an_run *r, const an_band_series *s, const an_band_gone *g)
{
    fprintf(out, "vanished band: %s #%d z %.4g..%.4g, last seen at %s %g (lived %g): faded into the mixed bed; "
                 "no %s band grew over its place\n", r->species[g->band.species], g->band.id, g->band.z_lo,
            g->band.z_hi, an_run_rev_unit(r), s->samples[g->last].rev, g->lived, r->species[g->band.species]);
}

static int write_csvs(const char *csv, const char *ev, const an_run *r, const an_band_series *s, const an_band_opts *o)
{
    FILE *f = fopen(csv, "w");
    if (!f) { perror(csv); return AN_IO; }
    fprintf(f, "# tumbler-analyze bands: %s\n", r->path);
    fprintf(f, "# contrast %g (noise 1/sqrt(V)), species threshold %g, min width %g d, min life %g rev, min after "
               "%g rev, gap %g rev; band: its id (kept by overlap and across gaps)\n",
            o->contrast, o->threshold, o->min_width, o->min_life, o->min_after, o->gap);
    fprintf(f, "revolution [%s],step [1],band [1],species,z_lo [d],z_hi [d],width [d]\n", an_run_rev_unit(r));
    for (long long t = 0; t < s->nsamples; t++) {
        const an_band_sample *sm = &s->samples[t];
        for (int j = 0; j < sm->count; j++) {
            const an_band *b = &s->bands[sm->first + j];
            fprintf(f, "%.6f,%lld,%d,%s,%.6g,%.6g,%.6g\n", sm->rev, sm->step, b->id, r->species[b->species],
                    b->z_lo, b->z_hi, b->z_hi - b->z_lo);
        }
    }
    if (fclose(f) != 0) { perror(csv); return AN_IO; }
    if (!(f = fopen(ev, "w"))) { perror(ev); return AN_IO; }
    fprintf(f, "# tumbler-analyze bands: merge events of %s\n", r->path);
    fprintf(f, "# revolution: the first sample after the merge; z: the middle of the gap between the merging bands;"
               " vanished: species#band[z_lo:z_hi] at the sample before; kind: merge (two bands met) or overgrow"
               " (band_a or band_b faded at revolution_before, merged grew over the gap to its place)\n");
    fprintf(f, "event [1],revolution [%s],revolution_before [%s],step [1],z [d],z_lo [d],z_hi [d],species,"
               "band_a [1],band_b [1],merged [1],vanished,kind\n", an_run_rev_unit(r), an_run_rev_unit(r));
    for (int i = 0; i < s->nevents; i++) {
        const an_band_event *e = &s->events[i];
        fprintf(f, "%d,%.6f,%.6f,%lld,%.6g,%.6g,%.6g,%s,%d,%d,%d,", e->number, s->samples[e->after].rev,
                s->samples[e->before].rev, s->samples[e->after].step, e->z, e->z_lo, e->z_hi,
                r->species[e->species], e->id_a, e->id_b, e->id_merged);
        for (int v = 0; v < e->nvanished; v++) {
            const an_band *b = &s->vanished[e->vanished_first + v];
            fprintf(f, "%s%s#%d[%.6g:%.6g]", v ? ";" : "", r->species[b->species], b->id, b->z_lo, b->z_hi);
        }
        fprintf(f, ",%s\n", e->kind == AN_MERGE_OVERGROW ? "overgrow" : "merge");
    }
    if (fclose(f) != 0) { perror(ev); return AN_IO; }
    return AN_OK;
}

static int draw(const char *png, const an_run *r, const an_band_series *s)
{
    int rc = an_plot_begin(png, 1200, 600);
    if (rc) return rc;
    an_plot_species_colours(r);
    double L = r->box[2] > 0 ? r->box[2] : r->nslices * r->slice_width;
    long long T = s->nsamples;
    double step = T > 1 ? s->samples[1].rev - s->samples[0].rev : 1.0;
    double x0 = s->samples[0].rev - step, x1 = s->samples[T - 1].rev;
    plvpor(AN_VP_XMIN, AN_VP_XMAX, AN_VP_YMIN, AN_VP_YMAX);
    plwind(x0, x1, 0, L);
    for (long long t = 0; t < T; t++) {    /* column t spans (rev t-1, rev t], as spacetime */
        const an_band_sample *sm = &s->samples[t];
        double xl = t > 0 ? s->samples[t - 1].rev : x0, xr = sm->rev;
        for (int j = 0; j < sm->count; j++) {
            const an_band *b = &s->bands[sm->first + j];
            PLFLT xs[4] = {xl, xr, xr, xl}, ys[4] = {b->z_lo, b->z_lo, b->z_hi, b->z_hi};
            plcol0(2 + b->species);
            plfill(4, xs, ys);
        }
    }
    plcol0(1);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab(r->omega > 0 ? "revolutions" : "time [MD units] (no omega in the file)", "axial position z [d]",
          "axial bands (white: mixed bed, no band); merge events numbered (circles; overgrow: dashed from the fade)");
    for (int i = 0; i < s->nevents; i++) {
        const an_band_event *e = &s->events[i];
        PLFLT ex = s->samples[e->after].rev, ez = e->z;
        plcol0(1);
        if (e->kind == AN_MERGE_OVERGROW) {   /* its span: from the faded band's last sample */
            pllsty(2);
            pljoin(s->samples[e->before].rev, ez, ex, ez);
            pllsty(1);
        }
        plssym(0, 1.6);
        plpoin(1, &ex, &ez, 4);
        char num[16];
        snprintf(num, sizeof num, "%d", e->number);
        plptex(ex, ez + 0.03 * L, 1, 0, 0.5, num);
    }
    an_plot_legend(r, 1);
    an_plot_end();
    return AN_OK;
}

/* What `bands` was asked: options and output paths. */
typedef struct {
    an_band_opts bo;
    an_opts o;
    char png[4200], csv[4200], ev[4200];
} bands_args;

/* Read: the options and the run. AN_OK, or a code to return (-1: --help printed). */
static int bands_read(int argc, char **argv, bands_args *a, an_run *r)
{
    char **rest = malloc(sizeof *rest * (size_t)(argc + 1));
    if (!rest) return AN_IO;
    int nrest, rc;
    if ((rc = an_bands_parse(argc, argv, usage, &a->bo, rest, &nrest)) ||
        (rc = an_parse(nrest, rest, 0, usage, "bands", &a->o))) {
        free(rest);
        return rc;
    }
    free(rest);
    if ((rc = an_out_paths(a->o.out, a->png, a->csv, sizeof a->png))) return rc;
    if ((size_t)snprintf(a->ev, sizeof a->ev, "%s-events.csv", a->o.out) >= sizeof a->ev) return AN_USAGE;
    if ((rc = an_run_open(r, a->o.input))) return rc;
    if ((rc = an_run_need_profiles(r, "bands"))) an_run_close(r);
    return rc;
}

/* Compute: the bands, their events and the vanished bands. */
static int bands_compute(const an_run *r, const an_band_opts *bo, an_band_series *s)
{
    int rc = an_bands_track(r, bo, s);
    if (!rc && s->missing)
        fprintf(stderr, "tumbler-analyze: warning: %lld of %lld profiles are missing (segment files gone?): left out\n",
                s->missing, r->nprofiles);
    return rc;
}

/* Draw: the CSVs, the PNG and the report on stdout. */
static int bands_draw(const bands_args *a, const an_run *r, const an_band_series *s)
{
    int rc;
    if ((rc = write_csvs(a->csv, a->ev, r, s, &a->bo)) || (rc = draw(a->png, r, s))) return rc;
    long long T = s->nsamples;
    int cmin = 1 << 30, cmax = 0, nover = 0;
    for (long long t = 0; t < T; t++) {
        if (s->samples[t].count < cmin) cmin = s->samples[t].count;
        if (s->samples[t].count > cmax) cmax = s->samples[t].count;
    }
    for (int i = 0; i < s->nevents; i++) nover += s->events[i].kind == AN_MERGE_OVERGROW;
    printf("bands: %lld samples, %s %g..%g: %d bands at the first, %d at the last (min %d, max %d); %d merge events "
           "(%d overgrow); %d vanished band%s\n", T, an_run_rev_unit(r), s->samples[0].rev, s->samples[T - 1].rev,
           s->samples[0].count, s->samples[T - 1].count, cmin, cmax, s->nevents, nover, s->ngone,
           s->ngone == 1 ? "" : "s");
    if (s->unconfirmed)
        printf("bands: %d more merges within the last %g revolutions, not yet confirmed (--min-after %g): not events\n",
               s->unconfirmed, a->bo.min_after, a->bo.min_after);
    if (s->candidates > s->nevents - nover)
        printf("bands: %d merge candidates, %d of them final events (the others: short-lived bands, flickers that "
               "came back, dips, repeats)\n", s->candidates, s->nevents - nover);
    an_bands_print_segregation(stdout, r, s, &a->bo);
    printf("band count:");
    int shown = T < 12 ? (int)T : 12;
    for (int i = 0; i < shown; i++) {
        long long t = shown > 1 ? (T - 1) * i / (shown - 1) : 0;
        printf("%s %s %g: %d", i ? "," : "", an_run_rev_unit(r), s->samples[t].rev, s->samples[t].count);
    }
    printf("\n");
    for (int i = 0; i < s->nevents; i++) print_event(stdout, r, s, &s->events[i]);
    for (int i = 0; i < s->ngone; i++) print_gone(stdout, r, s, &s->gone[i]);
    printf("wrote %s\nwrote %s\nwrote %s\n", a->png, a->csv, a->ev);
    return AN_OK;
}

int an_bands_main(int argc, char **argv)
{
    bands_args a;
    an_run r;
    an_band_series s;
    int rc = bands_read(argc, argv, &a, &r);
    if (rc) return rc < 0 ? AN_OK : rc;
    if (!(rc = bands_compute(&r, &a.bo, &s))) {
        rc = bands_draw(&a, &r, &s);
        an_bands_free(&s);
    }
    an_run_close(&r);
    return rc;
}
