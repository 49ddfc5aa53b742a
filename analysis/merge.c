/* merge: the paper's Fig. 11. The particles of the two merging bands and
 * of the bands that vanish between them are identified in a frame before
 * the event (by species and axial position: every particle of the band's
 * species inside its axial extent, at any depth; for m only the inner
 * halves of its bands), and located in a frame after it: per species, the
 * fractions that ended in the merged band, in each of its neighbours, and
 * elsewhere. Images of each set before and after (render.h). Particle
 * identity is the index in particles/all (the engine never reorders). */
#include "bands.h"
#include "render.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "usage: tumbler-analyze merge INPUT --event K [band options] [-o OUT]\n"
    "       tumbler-analyze merge INPUT --from REV1 --to REV2 --z Z1,Z2 [band options] [-o OUT]\n"
    "Tracks the particles of a band merge (the paper's Fig. 11): merge event K of `bands`\n"
    "(same band options: --species-threshold, --min-width, --min-life, --min-after), or the bands at REV1\n"
    "whose centres lie in Z1..Z2 (the first and last of one species merge, those between\n"
    "vanish) followed to REV2. Prints and writes to OUT.csv, per species, the fractions of\n"
    "the tracked particles in the merged band, its neighbours and elsewhere; images\n"
    "OUT-before-all.png, OUT-after-all.png, OUT-before-X.png, OUT-after-X.png per species X.\n";

typedef struct {
    int event;                /* --event K, 0 if not given */
    double from, to, z1, z2;  /* explicit window; from < 0 if not given */
    int has_to, has_z;
} merge_opts;

static int parse_own(int argc, char **argv, merge_opts *m, char **rest, int *nrest)
{
    memset(m, 0, sizeof *m);
    m->from = -1;
    int n = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int ev = !strcmp(a, "--event"), fr = !strcmp(a, "--from"), to = !strcmp(a, "--to"), z = !strcmp(a, "--z");
        if (!ev && !fr && !to && !z) {
            rest[n++] = argv[i];
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "tumbler-analyze: %s needs a value\n%s", a, usage);
            return AN_USAGE;
        }
        const char *val = argv[++i];
        char *end;
        errno = 0;
        int ok;
        if (z) {
            m->z1 = strtod(val, &end);
            ok = !errno && end != val && *end == ',';
            if (ok) {
                const char *p = end + 1;
                m->z2 = strtod(p, &end);
                ok = !errno && end != p && !*end && isfinite(m->z1) && isfinite(m->z2) && m->z2 > m->z1;
            }
            m->has_z = 1;
        } else {
            double x = strtod(val, &end);
            ok = !errno && end != val && !*end && isfinite(x) && x >= 0;
            if (ev) { ok = ok && x >= 1 && x <= 1e9 && x == (long long)x; m->event = (int)x; }
            if (fr) m->from = x;
            if (to) { m->to = x; m->has_to = 1; }
        }
        if (!ok) {
            fprintf(stderr, "tumbler-analyze: bad value for %s: %s\n%s", a, val, usage);
            return AN_USAGE;
        }
    }
    *nrest = n;
    for (int i = 0; i < n; i++)      /* --help: the shared parser prints the usage */
        if (!strcmp(rest[i], "--help") || !strcmp(rest[i], "-h")) return AN_OK;
    int expl = m->from >= 0 || m->has_to || m->has_z;
    if (m->event && expl) {
        fprintf(stderr, "tumbler-analyze: give --event K or --from/--to/--z, not both\n%s", usage);
        return AN_USAGE;
    }
    if (!m->event && !(m->from >= 0 && m->has_to && m->has_z)) {
        fprintf(stderr, "tumbler-analyze: need --event K, or all of --from REV1 --to REV2 --z Z1,Z2\n%s", usage);
        return AN_USAGE;
    }
    if (!m->event && !(m->to > m->from)) {
        fprintf(stderr, "tumbler-analyze: --to must be after --from\n%s", usage);
        return AN_USAGE;
    }
    return AN_OK;
}

/* Frames: the last at or before rev (dir < 0) or the first at or after it. */
static long long frame_near(const an_run *r, double rev, int dir)
{
    double tol = 1e-6 + (r->omega > 0 ? r->dt * r->omega / (2 * M_PI) : 0);
    long long k = -1;
    for (long long t = 0; t < r->nframes; t++) {
        double fr = an_run_rev(r, r->frame_time[t]);
        if (isnan(fr)) continue;
        if (dir < 0 && fr <= rev + tol) k = t;
        if (dir > 0 && fr >= rev - tol && k < 0) k = t;
    }
    return k;
}

/* The part of band b whose particles of species `name` are tracked: all of
 * it, or for m its inner half (the half nearer the event's middle zc; the
 * middle half if it holds zc). */
static void tracked_range(const an_run *r, const an_band *b, double zc, double *lo, double *hi)
{
    *lo = b->z_lo;
    *hi = b->z_hi;
    if (strcmp(r->species[b->species], "m")) return;
    double mid = 0.5 * (b->z_lo + b->z_hi), q = 0.25 * (b->z_hi - b->z_lo);
    if (b->z_hi <= zc) *lo = mid;
    else if (b->z_lo >= zc) *hi = mid;
    else { *lo = b->z_lo + q; *hi = b->z_hi - q; }
}

typedef struct {
    int species;
    int merging;              /* 1: the merging species, 0: a vanishing one */
    char bands[512];          /* description of the tracked ranges */
    long long n, in_merged, in_left, in_right, elsewhere;
    long long gap_left, gap_right;   /* of elsewhere: between the merged band and a neighbour */
} track_set;

static int in_band(const an_band *b, double z)
{
    return b && z >= b->z_lo && z < b->z_hi;
}

static int read_frame(const an_run *r, long long t, float *pos)
{
    int got = an_run_frame(r, t, pos);
    if (got == 1) {
        fprintf(stderr, "tumbler-analyze: %s: the frame at step %lld is missing (its segment file is gone)\n",
                r->path, r->frame_step[t]);
        return AN_BAD_INPUT;
    }
    return got;
}

/* What `merge` was asked. */
typedef struct {
    merge_opts m;
    an_band_opts bo;
    an_opts o;
    char csv[4200], png[4300];
} merge_args;

/* What it found: the bands and frames before and after, the sets. */
typedef struct {
    an_band_series s;
    long long tb, ta, fb, fa;      /* samples and frames before and after */
    an_band A, B, V[64];           /* the merging bands and the vanished ones, before */
    int nv;
    const an_band *src[66];        /* A, B, V: the tracked bands */
    int nsrc;
    const an_band *M, *Lb, *Rb;    /* after: the merged band and its neighbours */
    double zc, rev_b, rev_a;
    float *before, *after;
    track_set set[AN_MAX_SPECIES];
    int nset;
} merge_result;

/* Read: the options and the run (with profiles). AN_OK, or a code to
 * return (-1: --help printed). */
static int merge_read(int argc, char **argv, merge_args *a, an_run *r)
{
    char **rest = malloc(sizeof *rest * (size_t)(argc + 1)), **rest2 = malloc(sizeof *rest2 * (size_t)(argc + 1));
    if (!rest || !rest2) { free(rest); free(rest2); return AN_IO; }
    int n1, n2, rc;
    if ((rc = an_bands_parse(argc, argv, usage, &a->bo, rest, &n1)) ||
        (rc = parse_own(n1, rest, &a->m, rest2, &n2)) ||
        (rc = an_parse(n2, rest2, 0, usage, "merge", &a->o))) {
        free(rest);
        free(rest2);
        return rc;
    }
    free(rest);
    free(rest2);
    if ((rc = an_out_paths(a->o.out, a->png, a->csv, sizeof a->csv))) return rc;
    if ((rc = an_run_open(r, a->o.input))) return rc;
    if ((rc = an_run_need_profiles(r, "merge"))) an_run_close(r);
    return rc;
}

/* With --event K: the bands before (the last sample where the vanishing
 * bands were widest together, both merging bands present) and the
 * revolutions the frames must reach: at or before *rb, at or after *ra. */
static int select_event(const an_run *r, const merge_args *a, merge_result *x, double *rb, double *ra, double *rm)
{
    const an_band_series *s = &x->s;
    if (a->m.event > s->nevents) {
        fprintf(stderr, "tumbler-analyze: %s: --event %d: the run has %d merge event%s (see `bands`)\n", r->path,
                a->m.event, s->nevents, s->nevents == 1 ? "" : "s");
        return AN_BAD_INPUT;
    }
    const an_band_event *e = &s->events[a->m.event - 1];
    if (e->nvanished > 64) {
        fprintf(stderr, "tumbler-analyze: %s: merge event %d has %d vanished bands; at most 64 are tracked\n",
                r->path, a->m.event, e->nvanished);
        return AN_BAD_INPUT;
    }
    double wbest = -1;
    x->tb = -1;
    for (long long t = 0; t <= e->before; t++) {
        if (!an_bands_find(s, t, e->id_a) || !an_bands_find(s, t, e->id_b)) continue;
        double w = 0;
        int all = 1;
        for (int v = 0; v < e->nvanished; v++) {
            const an_band *b = an_bands_find(s, t, s->vanished[e->vanished_first + v].id);
            if (b) w += b->z_hi - b->z_lo;
            else all = 0;
        }
        if (all && w >= wbest) { wbest = w; x->tb = t; }
    }
    if (x->tb < 0) x->tb = e->before;
    x->A = *an_bands_find(s, e->before, e->id_a);
    x->B = *an_bands_find(s, e->before, e->id_b);
    if (an_bands_find(s, x->tb, e->id_a)) x->A = *an_bands_find(s, x->tb, e->id_a);
    if (an_bands_find(s, x->tb, e->id_b)) x->B = *an_bands_find(s, x->tb, e->id_b);
    x->nv = 0;
    for (int v = 0; v < e->nvanished; v++) {
        const an_band *b = an_bands_find(s, x->tb, s->vanished[e->vanished_first + v].id);
        x->V[x->nv++] = b ? *b : s->vanished[e->vanished_first + v];
    }
    *rb = s->samples[x->tb].rev;
    *rm = s->samples[e->after].rev;
    *ra = *rm + (*rm - *rb);   /* as long after the merge as the vanishing took */
    return AN_OK;
}

/* With --from/--to/--z: the bands at REV1 whose centres lie in Z1..Z2. */
static int select_window(const an_run *r, const merge_args *a, merge_result *x)
{
    const an_band_series *s = &x->s;
    const merge_opts *m = &a->m;
    const an_band_sample *sm = &s->samples[x->tb];
    int first = -1, last = -1;
    for (int j = 0; j < sm->count; j++) {
        const an_band *b = &s->bands[sm->first + j];
        double c = 0.5 * (b->z_lo + b->z_hi);
        if (c < m->z1 || c > m->z2) continue;
        if (first < 0) first = j;
        last = j;
    }
    int bad = first < 0 || last - first < 2 ||
              s->bands[sm->first + first].species != s->bands[sm->first + last].species;
    for (int j = first + 1; !bad && j < last; j++)
        if (s->bands[sm->first + j].species == s->bands[sm->first + first].species) bad = 1;
    if (bad || last - first - 1 > 64) {
        fprintf(stderr, "tumbler-analyze: %s: --z %g,%g at %s %g: the bands whose centres lie there must be two "
                        "of one species with only other species between; they are:",
                r->path, m->z1, m->z2, an_run_rev_unit(r), sm->rev);
        for (int j = first; j >= 0 && j <= last; j++) {
            const an_band *b = &s->bands[sm->first + j];
            fprintf(stderr, " %s (z %g..%g)", r->species[b->species], b->z_lo, b->z_hi);
        }
        fprintf(stderr, "%s\n", first < 0 ? " none" : "");
        return AN_BAD_INPUT;
    }
    x->A = s->bands[sm->first + first];
    x->B = s->bands[sm->first + last];
    x->nv = 0;
    for (int j = first + 1; j < last; j++) x->V[x->nv++] = s->bands[sm->first + j];
    return AN_OK;
}

/* Is particle p (species c, z before) in one of the set's tracked ranges? */
static int tracked(const an_run *r, const merge_result *x, int c, double z)
{
    for (int i = 0; i < x->nsrc; i++) {
        if (x->src[i]->species != c) continue;
        double lo, hi;
        tracked_range(r, x->src[i], x->zc, &lo, &hi);
        if (z >= lo && z < hi) return 1;
    }
    return 0;
}

/* Compute: the bands, the event's frames, the sets and where they went. */
static int merge_compute(const an_run *r, const merge_args *a, merge_result *x)
{
    int rc;
    const merge_opts *m = &a->m;
    if ((rc = an_bands_track(r, &a->bo, &x->s))) return rc;
    const an_band_series *s = &x->s;
    if (m->event) {
        double rb, ra, rm;
        if ((rc = select_event(r, a, x, &rb, &ra, &rm))) return rc;
        if (r->nframes <= 0 || r->nparticles <= 0) {
            fprintf(stderr, "tumbler-analyze: %s: merge event %d (%s %g -> %g) needs frames (particles/all/position): "
                            "one at or before %s %g and one at or after %g (or the last, if the run ends sooner), "
                            "and the file has none\n", r->path, m->event, an_run_rev_unit(r), rb, rm,
                    an_run_rev_unit(r), rb, ra);
            return AN_BAD_INPUT;
        }
        x->fb = frame_near(r, rb, -1);
        x->fa = frame_near(r, ra, 1);
        if (x->fa < 0) {
            x->fa = frame_near(r, INFINITY, -1);
            if (x->fa >= 0 && an_run_rev(r, r->frame_time[x->fa]) < rm - 1e-9) x->fa = -1;
        }
        if (x->fb < 0 || x->fa < 0) {
            fprintf(stderr, "tumbler-analyze: %s: merge event %d (%s %g..%g) needs a frame at or before %s %g and one "
                            "at or after %g; the frames are at %s %g..%g\n",
                    r->path, m->event, an_run_rev_unit(r), rb, rm, an_run_rev_unit(r), rb, rm, an_run_rev_unit(r),
                    an_run_rev(r, r->frame_time[0]), an_run_rev(r, r->frame_time[r->nframes - 1]));
            return AN_BAD_INPUT;
        }
    } else {
        if ((rc = an_run_need_frames(r, "merge"))) return rc;
        x->tb = an_bands_sample_at(r, s, m->from);
        x->fb = frame_near(r, m->from, -1);
        x->fa = frame_near(r, m->to, -1);
        if (x->tb < 0 || x->fb < 0 || x->fa < 0 || x->fa == x->fb) {
            fprintf(stderr, "tumbler-analyze: %s: --from %g --to %g: needs a profile and a frame at or before %g and "
                            "a later frame at or before %g\n", r->path, m->from, m->to, m->from, m->to);
            return AN_BAD_INPUT;
        }
        if ((rc = select_window(r, a, x))) return rc;
    }
    x->rev_b = an_run_rev(r, r->frame_time[x->fb]);
    x->rev_a = an_run_rev(r, r->frame_time[x->fa]);
    x->ta = an_bands_sample_at(r, s, x->rev_a);
    if (x->ta < 0) x->ta = s->nsamples - 1;
    x->zc = 0.5 * (x->A.z_hi + x->B.z_lo);

    /* the merged band after: the one of the merging species overlapping
     * A..B most; its neighbours */
    const an_band_sample *sa = &s->samples[x->ta];
    int jm = -1;
    double best = 0;
    for (int j = 0; j < sa->count; j++) {
        const an_band *b = &s->bands[sa->first + j];
        double ov = fmin(b->z_hi, x->B.z_hi) - fmax(b->z_lo, x->A.z_lo);
        if (b->species == x->A.species && ov > best) { best = ov; jm = j; }
    }
    if (jm < 0) {
        fprintf(stderr, "tumbler-analyze: %s: at %s %g no %s band overlaps z %g..%g, where the %s bands merged\n",
                r->path, an_run_rev_unit(r), sa->rev, r->species[x->A.species], x->A.z_lo, x->B.z_hi,
                r->species[x->A.species]);
        return AN_BAD_INPUT;
    }
    x->M = &s->bands[sa->first + jm];
    x->Lb = jm > 0 ? x->M - 1 : NULL;
    x->Rb = jm + 1 < sa->count ? x->M + 1 : NULL;

    long long N = r->nparticles;
    x->before = malloc(sizeof *x->before * 3 * (size_t)N);
    x->after = malloc(sizeof *x->after * 3 * (size_t)N);
    if (!x->before || !x->after) { fprintf(stderr, "tumbler-analyze: out of memory\n"); return AN_IO; }
    if ((rc = read_frame(r, x->fb, x->before)) || (rc = read_frame(r, x->fa, x->after))) return rc;

    /* the sets: the merging species from A and B, each vanishing species
     * from its vanished bands */
    x->nsrc = 0;
    x->src[x->nsrc++] = &x->A;
    x->src[x->nsrc++] = &x->B;
    for (int v = 0; v < x->nv; v++) x->src[x->nsrc++] = &x->V[v];
    x->nset = 0;
    for (int i = 0; i < x->nsrc; i++) {
        int c = x->src[i]->species, k;
        for (k = 0; k < x->nset && x->set[k].species != c; k++) {}
        if (k == x->nset) {
            memset(&x->set[k], 0, sizeof x->set[k]);
            x->set[k].species = c;
            x->set[k].merging = c == x->A.species;
            x->nset++;
        }
        double lo, hi;
        tracked_range(r, x->src[i], x->zc, &lo, &hi);
        size_t len = strlen(x->set[k].bands);
        snprintf(x->set[k].bands + len, sizeof x->set[k].bands - len, "%s#%d[%.6g:%.6g]", len ? ";" : "",
                 x->src[i]->id, lo, hi);
    }
    for (long long p = 0; p < N; p++) {
        int c = r->species_of[p], k;
        for (k = 0; k < x->nset && x->set[k].species != c; k++) {}
        if (k == x->nset || !tracked(r, x, c, x->before[3 * p + 2])) continue;
        double za = x->after[3 * p + 2];
        track_set *t = &x->set[k];
        t->n++;
        if (in_band(x->M, za)) t->in_merged++;
        else if (in_band(x->Lb, za)) t->in_left++;
        else if (in_band(x->Rb, za)) t->in_right++;
        else {
            t->elsewhere++;
            /* not in a band, but next to the merged one: in a gap that no
             * band fills (the default rules' bands need contrast) */
            if (x->Lb && za >= x->Lb->z_hi && za < x->M->z_lo) t->gap_left++;
            else if (x->Rb && za >= x->M->z_hi && za < x->Rb->z_lo) t->gap_right++;
        }
    }
    return AN_OK;
}

static int write_csv(const merge_args *a, const an_run *r, const merge_result *x)
{
    const an_band *M = x->M, *Lb = x->Lb, *Rb = x->Rb;
    FILE *f = fopen(a->csv, "w");
    if (!f) { perror(a->csv); return AN_IO; }
    fprintf(f, "# tumbler-analyze merge: %s\n", r->path);
    fprintf(f, "# before: frame at %s %.6g (step %lld), bands of the profile at %.6g; after: frame at %.6g (step %lld), "
               "bands of the profile at %.6g\n", an_run_rev_unit(r), x->rev_b, r->frame_step[x->fb],
            x->s.samples[x->tb].rev, x->rev_a, r->frame_step[x->fa], x->s.samples[x->ta].rev);
    fprintf(f, "# merged band: %s #%d z %.6g..%.6g; left neighbour: ", r->species[M->species], M->id, M->z_lo, M->z_hi);
    if (Lb) fprintf(f, "%s #%d z %.6g..%.6g", r->species[Lb->species], Lb->id, Lb->z_lo, Lb->z_hi);
    else fprintf(f, "none");
    fprintf(f, "; right neighbour: ");
    if (Rb) fprintf(f, "%s #%d z %.6g..%.6g\n", r->species[Rb->species], Rb->id, Rb->z_lo, Rb->z_hi);
    else fprintf(f, "none\n");
    fprintf(f, "# tracked: particles of the species inside these axial ranges before (m: inner halves only)\n");
    fprintf(f, "species,role,tracked_ranges,particles [1],in_merged [1],in_left [1],in_right [1],elsewhere [1],"
               "frac_merged [1],frac_left [1],frac_right [1],frac_elsewhere [1],in_gap_left [1],in_gap_right [1],"
               "frac_gap_left [1],frac_gap_right [1]\n");
    for (int k = 0; k < x->nset; k++) {
        const track_set *t = &x->set[k];
        double d = t->n > 0 ? (double)t->n : 1;
        fprintf(f, "%s,%s,%s,%lld,%lld,%lld,%lld,%lld,%.6f,%.6f,%.6f,%.6f,%lld,%lld,%.6f,%.6f\n",
                r->species[t->species], t->merging ? "merging" : "vanishing", t->bands, t->n, t->in_merged,
                t->in_left, t->in_right, t->elsewhere, t->in_merged / d, t->in_left / d, t->in_right / d,
                t->elsewhere / d, t->gap_left, t->gap_right, t->gap_left / d, t->gap_right / d);
    }
    if (fclose(f) != 0) { perror(a->csv); return AN_IO; }
    return AN_OK;
}

/* Draw: the CSV, the report on stdout, the images: everything, then each
 * set alone, before and after; marked with the affected bands' edges
 * before, the merged band's and its neighbours' after. */
static int merge_draw(merge_args *a, const an_run *r, const merge_result *x)
{
    int rc;
    if ((rc = write_csv(a, r, x))) return rc;
    const an_band *M = x->M;
    printf("merge: %s bands #%d (z %.4g..%.4g) and #%d (z %.4g..%.4g) at %s %g -> #%d (z %.4g..%.4g) at %g; vanished:",
           r->species[x->A.species], x->A.id, x->A.z_lo, x->A.z_hi, x->B.id, x->B.z_lo, x->B.z_hi, an_run_rev_unit(r),
           x->rev_b, M->id, M->z_lo, M->z_hi, x->rev_a);
    for (int v = 0; v < x->nv; v++)
        printf(" %s #%d (z %.4g..%.4g)", r->species[x->V[v].species], x->V[v].id, x->V[v].z_lo, x->V[v].z_hi);
    printf("\n");
    for (int k = 0; k < x->nset; k++) {
        const track_set *t = &x->set[k];
        double d = t->n > 0 ? (double)t->n : 1;
        printf("merge: %s (%s, %lld particles): %.3f in the merged band, %.3f in the left neighbour, %.3f in the right, "
               "%.3f elsewhere (%.3f in the gaps beside the merged band)\n", r->species[t->species],
               t->merging ? "merging" : "vanishing", t->n, t->in_merged / d, t->in_left / d, t->in_right / d,
               t->elsewhere / d, (t->gap_left + t->gap_right) / d);
    }
    long long N = r->nparticles;
    unsigned char *col = malloc(3 * (size_t)N), *keep = malloc((size_t)N);
    if (!col || !keep) { free(col); free(keep); fprintf(stderr, "tumbler-analyze: out of memory\n"); return AN_IO; }
    double mb[2 * 66], ma[4];
    int nmb = 0, nma = 0;
    for (int i = 0; i < x->nsrc; i++) {
        mb[nmb++] = x->src[i]->z_lo;
        mb[nmb++] = x->src[i]->z_hi;
    }
    if (x->Lb) ma[nma++] = x->Lb->z_lo;
    ma[nma++] = M->z_lo;
    ma[nma++] = M->z_hi;
    if (x->Rb) ma[nma++] = x->Rb->z_hi;
    an_render_colours(r, AN_COLOURS_PALETTE, col);
    for (int k = -1; k < x->nset && !rc; k++) {
        for (long long p = 0; p < N; p++)
            keep[p] = k < 0 || (r->species_of[p] == x->set[k].species && tracked(r, x, x->set[k].species,
                                                                                  x->before[3 * p + 2]));
        for (int when = 0; when < 2 && !rc; when++) {
            snprintf(a->png, sizeof a->png, "%s-%s-%s.png", a->o.out, when ? "after" : "before",
                     k < 0 ? "all" : r->species[x->set[k].species]);
            rc = an_render_drum_png(a->png, r, when ? x->after : x->before, AN_VIEW_TOP, keep, col, when ? ma : mb,
                                    when ? nma : nmb);
            if (!rc) printf("wrote %s\n", a->png);
        }
    }
    free(col);
    free(keep);
    if (!rc) printf("wrote %s\n", a->csv);
    return rc;
}

int an_merge_main(int argc, char **argv)
{
    merge_args a;
    an_run r;
    int rc = merge_read(argc, argv, &a, &r);
    if (rc) return rc < 0 ? AN_OK : rc;
    merge_result x;
    memset(&x, 0, sizeof x);
    if (!(rc = merge_compute(&r, &a, &x))) rc = merge_draw(&a, &r, &x);
    free(x.before);
    free(x.after);
    an_bands_free(&x.s);
    an_run_close(&r);
    return rc;
}
