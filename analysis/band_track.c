/* Axial bands from the volume profiles, tracked from sample to sample, and
 * their merge events (bands.h; rules in docs/analysis.md, "bands"):
 *   1. each slice takes its volume-weighted majority species, if that
 *      species' fraction reaches the threshold; other slices (and empty
 *      ones) are undecided and split between the bands on either side;
 *   2. runs of one species are bands; the narrowest band below the minimum
 *      width is absorbed, repeatedly: between two bands of one species it
 *      fuses them, otherwise it joins its wider neighbour;
 *   3. a band keeps the id of the band of the same species at the previous
 *      sample it overlaps most (a split: the larger overlap keeps it);
 *   4. a merge: a band overlapping two bands of its species at the previous
 *      sample; the bands between them vanished. Kept as an event if one of
 *      the vanished bands had lived at least min_life samples, and (with
 *      min_after > 0) the merged band then stays whole across the gap for
 *      min_after more samples: a band that merely dips below the majority
 *      for a while and comes back is not a merge.
 * Profiles stream one at a time; only the bands are kept. */
#include "bands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void an_band_opts_default(an_band_opts *o)
{
    o->threshold = 0;
    o->min_width = 2.0;
    o->min_life = 3;
    o->min_after = 0;
}

static void slice_bounds(const an_run *r, int k, double *lo, double *hi)
{
    double L = r->box[2] > 0 ? r->box[2] : r->nslices * r->slice_width;
    *lo = k * r->slice_width;
    *hi = k == r->nslices - 1 ? L : (k + 1) * r->slice_width;
    if (*hi > L) *hi = L;
}

/* Step 1: label[k] = species or -1 everywhere undecided. */
static void label_slices(const an_run *r, const double *vol, double threshold, int *label)
{
    int K = r->nspecies, S = r->nslices;
    for (int k = 0; k < S; k++) {
        double sum = 0, best = -1;
        int m = -1;
        for (int c = 0; c < K; c++) {
            double v = vol[c * S + k];
            sum += v;
            if (v > best) { best = v; m = c; }
        }
        label[k] = sum > 0 && best >= threshold * sum ? m : -1;
    }
    /* undecided runs: the left half to the left band, the rest to the right */
    for (int i = 0; i < S;) {
        if (label[i] >= 0) { i++; continue; }
        int j = i;
        while (j + 1 < S && label[j + 1] < 0) j++;
        int a = i > 0 ? label[i - 1] : -1, b = j + 1 < S ? label[j + 1] : -1;
        int n = j - i + 1;
        for (int k = i; k <= j; k++) {
            if (a < 0) label[k] = b;
            else if (b < 0) label[k] = a;
            else label[k] = k - i < n / 2 ? a : b;
        }
        i = j + 1;
    }
}

static double width_of(const an_run *r, int k_lo, int k_hi)
{
    double lo, hi, lo2, hi2;
    slice_bounds(r, k_lo, &lo, &hi);
    slice_bounds(r, k_hi, &lo2, &hi2);
    return hi2 - lo;
}

/* Step 2: runs -> bands (species, k_lo, k_hi) in out; returns the count. */
static int build_bands(const an_run *r, const int *label, double min_width, an_band *out)
{
    int S = r->nslices, n = 0;
    for (int k = 0; k < S;) {
        if (label[k] < 0) { k++; continue; }
        int j = k;
        while (j + 1 < S && label[j + 1] == label[k]) j++;
        out[n].species = label[k];
        out[n].k_lo = k;
        out[n].k_hi = j;
        n++;
        k = j + 1;
    }
    while (n > 1) {
        int w = -1;
        double wmin = min_width;
        for (int i = 0; i < n; i++) {
            double wd = width_of(r, out[i].k_lo, out[i].k_hi);
            if (wd < wmin) { wmin = wd; w = i; }
        }
        if (w < 0) break;
        int has_l = w > 0, has_r = w + 1 < n;
        if (has_l && has_r && out[w - 1].species == out[w + 1].species) {
            out[w - 1].k_hi = out[w + 1].k_hi;
            memmove(out + w, out + w + 2, sizeof *out * (size_t)(n - w - 2));
            n -= 2;
            continue;
        }
        int into;
        if (has_l && has_r)
            into = width_of(r, out[w - 1].k_lo, out[w - 1].k_hi) >= width_of(r, out[w + 1].k_lo, out[w + 1].k_hi)
                       ? w - 1 : w + 1;
        else
            into = has_l ? w - 1 : w + 1;
        if (into < w) out[into].k_hi = out[w].k_hi;
        else out[into].k_lo = out[w].k_lo;
        memmove(out + w, out + w + 1, sizeof *out * (size_t)(n - w - 1));
        n--;
    }
    for (int i = 0; i < n; i++) {
        double hi;
        slice_bounds(r, out[i].k_lo, &out[i].z_lo, &hi);
        slice_bounds(r, out[i].k_hi, &hi, &out[i].z_hi);
        out[i].id = -1;
    }
    return n;
}

static double overlap(const an_band *a, const an_band *b)
{
    double lo = fmax(a->z_lo, b->z_lo), hi = fmin(a->z_hi, b->z_hi);
    return hi > lo ? hi - lo : 0;
}

/* Growable arrays. */
static int reserve(void **p, long long *cap, long long need, size_t elem)
{
    if (need <= *cap && *p) return 0;   /* allocated even when empty: no NULL + 0 */
    long long c = *cap ? *cap : 64;
    while (c < need) c *= 2;
    void *q = realloc(*p, elem * (size_t)c);
    if (!q) return -1;
    *p = q;
    *cap = c;
    return 0;
}

typedef struct {
    long long bands, samples, events, vanished, ids;
} caps;

static int new_id(an_band_series *s, caps *cp, long long sample)
{
    if (reserve((void **)&s->birth, &cp->ids, s->nids + 1, sizeof *s->birth)) return -1;
    s->birth[s->nids] = sample;
    return s->nids++;
}

/* Step 3 and 4 between the previous sample's bands (old, no) and the
 * current ones (cur, nc) at sample index t. */
static int link_bands(an_band_series *s, caps *cp, const an_band_opts *o, const an_band *old, int no,
                      an_band *cur, int nc, long long t)
{
    int *claim = malloc(sizeof *claim * (size_t)(nc ? nc : 1));
    double *amount = malloc(sizeof *amount * (size_t)(nc ? nc : 1));
    if (!claim || !amount) { free(claim); free(amount); return -1; }
    for (int j = 0; j < nc; j++) {
        claim[j] = -1;
        amount[j] = 0;
        for (int i = 0; i < no; i++) {
            if (old[i].species != cur[j].species) continue;
            double ov = overlap(&old[i], &cur[j]);
            if (ov > amount[j]) { amount[j] = ov; claim[j] = i; }
        }
    }
    for (int j = 0; j < nc; j++) {
        int keeps = claim[j] >= 0;
        for (int j2 = 0; j2 < nc && keeps; j2++)   /* a split: the larger overlap keeps the id */
            if (j2 != j && claim[j2] == claim[j] &&
                (amount[j2] > amount[j] || (amount[j2] == amount[j] && j2 < j)))
                keeps = 0;
        cur[j].id = keeps ? old[claim[j]].id : new_id(s, cp, t);
        if (cur[j].id < 0) { free(claim); free(amount); return -1; }
    }
    free(claim);
    free(amount);

    for (int j = 0; j < nc; j++) {
        int prev = -1;
        for (int i = 0; i < no; i++) {
            if (old[i].species != cur[j].species || !(overlap(&old[i], &cur[j]) > 0)) continue;
            if (prev >= 0 && i > prev + 1) {
                long long life = 0;
                for (int v = prev + 1; v < i; v++) {
                    long long l = t - s->birth[old[v].id];
                    if (l > life) life = l;
                }
                if (life >= o->min_life) {
                    if (reserve((void **)&s->events, &cp->events, s->nevents + 1, sizeof *s->events) ||
                        reserve((void **)&s->vanished, &cp->vanished, s->nvanished + (i - prev - 1), sizeof *s->vanished))
                        return -1;
                    an_band_event *e = &s->events[s->nevents];
                    e->number = ++s->nevents;
                    e->before = t - 1;
                    e->after = t;
                    e->species = cur[j].species;
                    e->id_a = old[prev].id;
                    e->id_b = old[i].id;
                    e->id_merged = cur[j].id;
                    e->z = 0.5 * (old[prev].z_hi + old[i].z_lo);
                    e->z_lo = old[prev].z_lo;
                    e->z_hi = old[i].z_hi;
                    e->vanished_first = s->nvanished;
                    e->nvanished = i - prev - 1;
                    for (int v = prev + 1; v < i; v++) s->vanished[s->nvanished++] = old[v];
                }
            }
            prev = i;
        }
    }
    return 0;
}

/* Step 4's confirmation: keeps the events whose merged band exists and
 * covers the whole gap (where the vanished bands were) at each of the
 * min_after samples after the merge, renumbered 1.. in order; those the
 * run ends too soon for are counted apart. */
static void confirm_events(an_band_series *s, int min_after)
{
    int kept = 0;
    s->unconfirmed = 0;
    for (int i = 0; i < s->nevents; i++) {
        an_band_event e = s->events[i];
        if (e.after + min_after >= s->nsamples) {
            s->unconfirmed++;
            continue;
        }
        double gap_lo = s->vanished[e.vanished_first].z_lo;
        double gap_hi = s->vanished[e.vanished_first + e.nvanished - 1].z_hi;
        int whole = 1;
        for (long long t = e.after + 1; t <= e.after + min_after && whole; t++) {
            const an_band *b = an_bands_find(s, t, e.id_merged);
            whole = b && b->z_lo <= gap_lo && gap_hi <= b->z_hi;
        }
        if (!whole) continue;
        e.number = ++kept;
        s->events[kept - 1] = e;
    }
    s->nevents = kept;
}

int an_bands_track(const an_run *r, const an_band_opts *o, an_band_series *s)
{
    memset(s, 0, sizeof *s);
    caps cp = {0};
    int K = r->nspecies, S = r->nslices, rc = AN_OK;
    if (S < 1 || K < 1) {
        fprintf(stderr, "tumbler-analyze: %s: observables/axial_volume/value has no slices or no species\n", r->path);
        return AN_BAD_INPUT;
    }
    double *vol = malloc(sizeof *vol * (size_t)K * (size_t)S);
    int *label = malloc(sizeof *label * (size_t)S);
    an_band *cur = malloc(sizeof *cur * (size_t)S);
    if (!vol || !label || !cur) goto oom;
    for (long long p = 0; p < r->nprofiles; p++) {
        if (isnan(r->profile_time[p])) { s->missing++; continue; }
        int got = an_run_profile(r, p, vol);
        if (got == AN_BAD_INPUT) { rc = got; goto out; }
        if (got == 1) { s->missing++; continue; }
        label_slices(r, vol, o->threshold, label);
        int nc = build_bands(r, label, o->min_width, cur);
        long long t = s->nsamples;
        if (reserve((void **)&s->samples, &cp.samples, t + 1, sizeof *s->samples) ||
            reserve((void **)&s->bands, &cp.bands, s->nbands + nc, sizeof *s->bands))
            goto oom;
        if (t == 0) {
            for (int j = 0; j < nc; j++)
                if ((cur[j].id = new_id(s, &cp, t)) < 0) goto oom;
        } else {
            const an_band_sample *ps = &s->samples[t - 1];
            if (link_bands(s, &cp, o, s->bands + ps->first, ps->count, cur, nc, t)) goto oom;
        }
        an_band_sample *ns = &s->samples[t];
        ns->profile = p;
        ns->step = r->profile_step[p];
        ns->rev = an_run_rev(r, r->profile_time[p]);
        ns->first = s->nbands;
        ns->count = nc;
        if (nc > 0) memcpy(s->bands + s->nbands, cur, sizeof *cur * (size_t)nc);
        s->nbands += nc;
        s->nsamples++;
    }
    if (s->nsamples == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every profile is missing (their segment files are gone)\n", r->path);
        rc = AN_BAD_INPUT;
    }
    if (!rc && o->min_after > 0) confirm_events(s, o->min_after);
    goto out;
oom:
    fprintf(stderr, "tumbler-analyze: out of memory tracking bands\n");
    rc = AN_IO;
out:
    free(vol);
    free(label);
    free(cur);
    if (rc) an_bands_free(s);
    return rc;
}

void an_bands_free(an_band_series *s)
{
    free(s->bands);
    free(s->samples);
    free(s->events);
    free(s->vanished);
    free(s->birth);
    memset(s, 0, sizeof *s);
}

const an_band *an_bands_find(const an_band_series *s, long long sample, int id)
{
    const an_band_sample *sm = &s->samples[sample];
    for (int j = 0; j < sm->count; j++)
        if (s->bands[sm->first + j].id == id) return &s->bands[sm->first + j];
    return NULL;
}

long long an_bands_sample_at(const an_run *r, const an_band_series *s, double rev)
{
    double tol = 1e-6 + (r->omega > 0 ? r->dt * r->omega / (2 * M_PI) : 0);
    long long k = -1;
    for (long long t = 0; t < s->nsamples; t++)
        if (s->samples[t].rev <= rev + tol) k = t;
    return k;
}
