/* Axial bands from the volume profiles, tracked from sample to sample, and
 * their merge events (bands.h; rules in docs/analysis.md, "bands"):
 *   1. each slice takes the species whose volume fraction exceeds the bed's
 *      mix (the whole drum's fractions at that sample) most (contrast 0:
 *      the plain volume majority, if it reaches the threshold);
 *   2. runs of one species; the narrowest run below the minimum width is
 *      absorbed, repeatedly: between two runs of one species it fuses them,
 *      otherwise it joins its wider neighbour;
 *   3. a run is a band if its species' fraction over it exceeds the bed's
 *      mix or its surroundings' by `contrast` times the sampling noise of its
 *      solid volume; the others are mixed bed (no band);
 *   4. a band keeps the id of the band of the same species at the previous
 *      sample it overlaps most (a split: the larger overlap keeps it); one
 *      that overlaps none takes back the id of a band of its species unseen
 *      for at most `gap` revolutions whose last extent it overlaps most, so
 *      a flickering band keeps one identity;
 *   5. a merge candidate: a band overlapping two bands of its species at the
 *      previous sample; the bands between them (and those unseen within
 *      `gap` there) vanished. It is an event only when final: a vanished
 *      band (or both merging ones) had lived min_life revolutions, none of
 *      the vanished comes back, and the merged band stays whole across the
 *      gap for min_after revolutions; of candidates of one pair of bands or
 *      sharing a vanished band, the last counts;
 *   6. an overgrow (the second kind of merge, after all samples): a band F
 *      that lived min_life fades into the mixed bed (no band of its species
 *      overlaps its place at the next sample) and is not seen again; its
 *      nearest neighbour N of its species at F's last sample (only other
 *      species between) later covers the whole gap between them (and the
 *      last extents of the bands between, which never come back) up to
 *      less than the minimum width short of F's last extent (what is left
 *      could not be a band: were F there, the two would be one), at every
 *      sample for min_after revolutions and afterwards never fails to for
 *      longer than the gap (to the end), before any other band of F's
 *      species (but a blip, one that fades before min_life) takes F's
 *      place: an event at the first such sample, at the middle of the gap
 *      at F's last sample;
 *   7. a band that lived min_life, faded, was unseen for more than the gap
 *      by the end and is in no event is a vanished band.
 * Profiles stream one at a time; only the bands are kept. */
#include "bands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void an_band_opts_default(an_band_opts *o)
{
    o->threshold = 0;
    o->contrast = 3.5;
    o->min_width = 3.0;
    o->min_life = 10;
    o->min_after = 10;
    o->gap = 10;
}

static void slice_bounds(const an_run *r, int k, double *lo, double *hi)
{
    double L = r->box[2] > 0 ? r->box[2] : r->nslices * r->slice_width;
    *lo = k * r->slice_width;
    *hi = k == r->nslices - 1 ? L : (k + 1) * r->slice_width;
    if (*hi > L) *hi = L;
}

static double width_of(const an_run *r, int k_lo, int k_hi)
{
    double lo, hi, lo2, hi2;
    slice_bounds(r, k_lo, &lo, &hi);
    slice_bounds(r, k_hi, &lo2, &hi2);
    return hi2 - lo;
}

/* The bed's mix at this sample: each species' share of all solid volume. */
static void bed_mix(const an_run *r, const double *vol, double *mix)
{
    int K = r->nspecies, S = r->nslices;
    double all = 0;
    for (int c = 0; c < K; c++) {
        mix[c] = 0;
        for (int k = 0; k < S; k++) mix[c] += vol[c * S + k];
        all += mix[c];
    }
    for (int c = 0; c < K; c++) mix[c] = all > 0 ? mix[c] / all : 0;
}

/* Step 1: label[k] = the species whose fraction exceeds the bed's mix most
 * (contrast > 0) or the majority (contrast 0, with the threshold); -1
 * undecided (empty, or below the threshold): split between the neighbours. */
static void label_slices(const an_run *r, const double *vol, const an_band_opts *o, int *label)
{
    int K = r->nspecies, S = r->nslices;
    double mix[AN_MAX_SPECIES];
    bed_mix(r, vol, mix);
    for (int k = 0; k < S; k++) {
        double sum = 0, best = -1, ex = -2;
        int m = -1, me = -1;
        for (int c = 0; c < K; c++) sum += vol[c * S + k];
        for (int c = 0; c < K; c++) {
            double v = vol[c * S + k];
            if (v > best) { best = v; m = c; }
            if (sum > 0 && v / sum - mix[c] > ex) { ex = v / sum - mix[c]; me = c; }
        }
        label[k] = -1;
        if (!(sum > 0)) continue;
        if (o->contrast > 0) label[k] = me;
        else if (best >= o->threshold * sum) label[k] = m;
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

/* A band's contrast: its species' volume fraction over the band minus that
 * of the bed's mix or of its surroundings (the band and half a drum diameter
 * each side; L/8 without a box), whichever is larger; *sigma the same in
 * units of the sampling noise AN_BAND_NOISE / sqrt(V) of the band's solid
 * volume V. */
static double band_contrast(const an_run *r, const double *vol, const an_band *b, double *sigma)
{
    int K = r->nspecies, S = r->nslices, c = b->species;
    double mix[AN_MAX_SPECIES];
    bed_mix(r, vol, mix);
    double half = r->box[0] > 0 ? 0.5 * r->box[0] : S * r->slice_width / 8;
    int hk = (int)(half / r->slice_width);
    int lo = b->k_lo - hk < 0 ? 0 : b->k_lo - hk, hi = b->k_hi + hk >= S ? S - 1 : b->k_hi + hk;
    double vb = 0, vc = 0, lb = 0, lc = 0;
    for (int k = lo; k <= hi; k++) {
        double all = 0;
        for (int q = 0; q < K; q++) all += vol[q * S + k];
        lb += all;
        lc += vol[c * S + k];
        if (k >= b->k_lo && k <= b->k_hi) { vb += all; vc += vol[c * S + k]; }
    }
    if (!(vb > 0)) { *sigma = 0; return 0; }
    double ex = fmax(vc / vb - mix[c], lb > vb ? vc / vb - (lc - vc) / (lb - vb) : -1);
    *sigma = ex / (AN_BAND_NOISE / sqrt(vb));
    return ex;
}

/* Step 3 (contrast > 0): the bands whose contrast is under `contrast` sigma
 * are mixed bed, not bands; the largest contrast of all is kept for the
 * summary. Returns the new count. */
static int keep_contrasted(const an_run *r, const double *vol, const an_band_opts *o, an_band *b, int n,
                           double *best_ex, double *best_sig, int *best_c)
{
    int kept = 0;
    *best_ex = 0;
    *best_sig = 0;
    *best_c = -1;
    for (int i = 0; i < n; i++) {
        double sig, ex = band_contrast(r, vol, &b[i], &sig);
        if (sig > *best_sig) { *best_sig = sig; *best_ex = ex; *best_c = b[i].species; }
        if (o->contrast <= 0 || sig >= o->contrast) b[kept++] = b[i];
    }
    return kept;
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
    long long bands, samples, events, vanished, ids, idl, idx;
} caps;

static int new_id(an_band_series *s, caps *cp, long long sample)
{
    if (reserve((void **)&s->birth, &cp->ids, s->nids + 1, sizeof *s->birth) ||
        reserve((void **)&s->last_seen, &cp->idl, s->nids + 1, sizeof *s->last_seen) ||
        reserve((void **)&s->last, &cp->idx, s->nids + 1, sizeof *s->last))
        return -1;
    s->birth[s->nids] = sample;
    s->last_seen[s->nids] = sample;
    return s->nids++;
}

/* An id unseen at sample t - 1 but within `gap` revolutions, of this
 * species, whose last extent overlaps b most and that no band of sample t
 * holds yet; -1 if none. */
static int dormant_id(const an_band_series *s, const an_band_opts *o, const an_band *b, const an_band *cur, int nc,
                      long long t, double rev)
{
    int best = -1;
    double most = 0;
    for (int id = 0; id < s->nids; id++) {
        long long ls = s->last_seen[id];
        if (ls >= t - 1 || s->last[id].species != b->species || rev - s->samples[ls].rev > o->gap + 1e-9) continue;
        double ov = overlap(&s->last[id], b);
        if (!(ov > most)) continue;
        int held = 0;
        for (int j = 0; j < nc && !held; j++) held = cur[j].id == id;
        if (!held) { most = ov; best = id; }
    }
    return best;
}

/* Step 3 and 4 between the previous sample's bands (old, no) and the
 * current ones (cur, nc) at sample index t (revolution rev). */
static int link_bands(an_band_series *s, caps *cp, const an_band_opts *o, const an_band *old, int no,
                      an_band *cur, int nc, long long t, double rev)
{
    int *claim = malloc(sizeof *claim * (size_t)(nc ? nc : 1));
    double *amount = malloc(sizeof *amount * (size_t)(nc ? nc : 1));
    if (!claim || !amount) { free(claim); free(amount); return -1; }
    for (int j = 0; j < nc; j++) {
        claim[j] = -1;
        amount[j] = 0;
        cur[j].id = -1;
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
        if (keeps) cur[j].id = old[claim[j]].id;
    }
    for (int j = 0; j < nc; j++) {
        if (cur[j].id >= 0) continue;
        int id = o->gap > 0 ? dormant_id(s, o, &cur[j], cur, nc, t, rev) : -1;
        cur[j].id = id >= 0 ? id : new_id(s, cp, t);
        if (cur[j].id < 0) { free(claim); free(amount); return -1; }
    }
    free(claim);
    free(amount);

    for (int j = 0; j < nc; j++) {
        int prev = -1;
        for (int i = 0; i < no; i++) {
            if (old[i].species != cur[j].species || !(overlap(&old[i], &cur[j]) > 0)) continue;
            if (prev >= 0) {
                /* the vanished: the bands between, and those unseen there within the gap */
                double glo = old[prev].z_hi, ghi = old[i].z_lo;
                int nv = 0;
                if (reserve((void **)&s->vanished, &cp->vanished, s->nvanished + (i - prev - 1) + s->nids,
                            sizeof *s->vanished))
                    return -1;
                an_band *v0 = s->vanished + s->nvanished;
                for (int v = prev + 1; v < i; v++) v0[nv++] = old[v];
                for (int id = 0; id < s->nids && o->gap > 0; id++) {
                    const an_band *d = &s->last[id];
                    long long ls = s->last_seen[id];
                    if (ls >= t - 1 || d->species == cur[j].species || rev - s->samples[ls].rev > o->gap + 1e-9 ||
                        d->z_lo < glo - 1e-9 || d->z_hi > ghi + 1e-9)
                        continue;
                    int held = 0;   /* back at this sample: not vanished */
                    for (int j2 = 0; j2 < nc && !held; j2++) held = cur[j2].id == id;
                    if (!held) v0[nv++] = *d;
                }
                double life = 0;
                for (int v = 0; v < nv; v++) {
                    long long b = s->birth[v0[v].id], end = s->last_seen[v0[v].id] + 1;
                    double l = (end < t ? s->samples[end].rev : rev) - s->samples[b].rev;
                    if (l > life) life = l;
                }
                /* a lasting separation is a band too: both merging bands lived min_life
                 * (the gap may have faded to mixed bed before they met) */
                double la = rev - s->samples[s->birth[old[prev].id]].rev, lb = rev - s->samples[s->birth[old[i].id]].rev;
                if (fmin(la, lb) > life) life = fmin(la, lb);
                s->candidates++;
                if (life >= o->min_life - 1e-9) {
                    if (reserve((void **)&s->events, &cp->events, s->nevents + 1, sizeof *s->events)) return -1;
                    an_band_event *e = &s->events[s->nevents];
                    e->number = ++s->nevents;
                    e->kind = AN_MERGE_MEET;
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
                    e->nvanished = nv;
                    s->nvanished += nv;
                }
            }
            prev = i;
        }
    }
    return 0;
}

/* Step 4's finality: keeps the candidates none of whose vanished bands is
 * seen again, whose merged band exists and covers the whole gap at every
 * sample of the min_after revolutions after the merge, and that no later
 * kept candidate shares a vanished band with (the flicker's last vanishing
 * counts); renumbered 1.. in order. Those the run ends too soon for are
 * counted apart. */
static void confirm_events(an_band_series *s, const an_band_opts *o)
{
    int n = s->nevents, kept = 0;
    char *ok = calloc((size_t)(n ? n : 1), 1);
    if (!ok) return;
    s->unconfirmed = 0;
    double end = s->samples[s->nsamples - 1].rev;
    for (int i = 0; i < n; i++) {
        const an_band_event *e = &s->events[i];
        int back = 0;
        for (int v = 0; v < e->nvanished && !back; v++) back = s->last_seen[s->vanished[e->vanished_first + v].id] >= e->after;
        if (back) continue;
        double t0 = s->samples[e->after].rev;
        const an_band *A = an_bands_find(s, e->before, e->id_a), *B = an_bands_find(s, e->before, e->id_b);
        double gap_lo = A->z_hi, gap_hi = B->z_lo;
        for (int v = 0; v < e->nvanished; v++) {
            const an_band *b = &s->vanished[e->vanished_first + v];
            gap_lo = fmin(gap_lo, b->z_lo);
            gap_hi = fmax(gap_hi, b->z_hi);
        }
        int whole = 1;
        for (long long t = e->after + 1; t < s->nsamples && s->samples[t].rev <= t0 + o->min_after + 1e-9 && whole; t++) {
            const an_band *b = an_bands_find(s, t, e->id_merged);
            whole = b && b->z_lo <= gap_lo && gap_hi <= b->z_hi;
        }
        if (!whole) continue;
        ok[i] = end >= t0 + o->min_after - 1e-9 ? 1 : 2;
    }
    for (int i = 0; i < n; i++) {   /* a later kept candidate with a shared vanished band supersedes */
        if (!ok[i]) continue;
        for (int j = i + 1; j < n && ok[i]; j++) {
            if (!ok[j]) continue;
            const an_band_event *x = &s->events[i], *y = &s->events[j];
            if ((x->id_a == y->id_a && x->id_b == y->id_b) || (x->id_a == y->id_b && x->id_b == y->id_a)) {
                ok[i] = 0;
                break;
            }
            for (int a = 0; a < s->events[i].nvanished && ok[i]; a++)
                for (int b = 0; b < s->events[j].nvanished; b++)
                    if (s->vanished[s->events[i].vanished_first + a].id == s->vanished[s->events[j].vanished_first + b].id) {
                        ok[i] = 0;
                        break;
                    }
        }
    }
    for (int i = 0; i < n; i++) {
        if (ok[i] == 2) s->unconfirmed++;
        if (ok[i] != 1) continue;
        an_band_event e = s->events[i];
        e.number = ++kept;
        s->events[kept - 1] = e;
    }
    s->nevents = kept;
    free(ok);
}

/* Did band id end in a kept event (vanished in it, or merged into the other)? */
static int in_event(const an_band_series *s, int id)
{
    for (int i = 0; i < s->nevents; i++) {
        const an_band_event *e = &s->events[i];
        if ((e->id_a == id || e->id_b == id) && e->id_merged != id) return 1;
        for (int v = 0; v < e->nvanished; v++)
            if (s->vanished[e->vanished_first + v].id == id) return 1;
    }
    return 0;
}

static int by_time(const void *a, const void *b)
{
    const an_band_event *x = a, *y = b;
    if (x->after != y->after) return x->after < y->after ? -1 : 1;
    if (x->before != y->before) return x->before < y->before ? -1 : 1;
    return x->kind - y->kind;
}

/* Revolutions band id lived: from its first sample to the one after its
 * last (or to the end). */
static double lifetime(const an_band_series *s, int id)
{
    long long end = s->last_seen[id] + 1;
    double until = end < s->nsamples ? s->samples[end].rev : s->samples[s->nsamples - 1].rev;
    return until - s->samples[s->birth[id]].rev;
}

/* A blip: a band that faded (no band of its species overlaps its place at
 * the next sample) before it had lived min_life. */
static int blip(const an_band_series *s, const an_band_opts *o, int id)
{
    long long ls = s->last_seen[id];
    if (ls >= s->nsamples - 1 || lifetime(s, id) >= o->min_life - 1e-9) return 0;
    const an_band_sample *nx = &s->samples[ls + 1];
    for (int j = 0; j < nx->count; j++) {
        const an_band *b = &s->bands[nx->first + j];
        if (b->species == s->last[id].species && overlap(b, &s->last[id]) > 0) return 0;
    }
    return 1;
}

/* Does band id at sample t cover [glo, ghi] up to less than the minimum
 * width short of the faded band's side (dir < 0: the band is below it)?
 * What is left is narrower than a band can be. */
static int covers(const an_band_series *s, const an_band_opts *o, int id, long long t, int dir, double glo, double ghi)
{
    const double eps = 1e-9;
    const an_band *b = an_bands_find(s, t, id);
    return b && (dir < 0 ? b->z_lo <= glo + eps && b->z_hi > ghi - o->min_width + eps
                         : b->z_lo < glo + o->min_width - eps && ghi - eps <= b->z_hi);
}

/* Step 6 for faded band f (its last sample tf) and its neighbour nb at tf
 * on side dir (-1: below f), with the bands between (their last extents):
 * the first sample from which nb covers the gap [glo, ghi] up to less than
 * the minimum width short of f's side for min_after revolutions, or -1
 * (never; or, with *pending set, too close to the end to tell). */
static long long overgrow_at(const an_band_series *s, const an_band_opts *o, const an_band *f, long long tf,
                             const an_band *nb, int dir, const an_band *between, int nbetween, double glo,
                             double ghi, int *pending)
{
    const double eps = 1e-9;
    double end = s->samples[s->nsamples - 1].rev;
    for (long long t = tf + 1; t < s->nsamples; t++) {
        const an_band_sample *sm = &s->samples[t];
        for (int j = 0; j < sm->count; j++) {   /* f's place taken by another band of its species */
            const an_band *b = &s->bands[sm->first + j];
            if (b->species == f->species && b->id != nb->id && overlap(b, f) > 0 && !blip(s, o, b->id))
                return -1;
        }
        int whole = 1;
        double t0 = sm->rev;
        long long t2;
        for (t2 = t; t2 < s->nsamples && s->samples[t2].rev <= t0 + o->min_after + eps && whole; t2++)
            whole = covers(s, o, nb->id, t2, dir, glo, ghi);
        if (!whole) continue;
        if (end < t0 + o->min_after - eps) { *pending = 1; return -1; }
        /* final: afterwards never off the place for longer than the gap */
        long long off = -1;
        int lost = 0;
        for (; t2 < s->nsamples && !lost; t2++) {
            if (covers(s, o, nb->id, t2, dir, glo, ghi)) off = -1;
            else if (off < 0) off = t2;
            lost = off >= 0 && s->samples[t2].rev - s->samples[off].rev > o->gap + eps;
        }
        if (lost) { t = off; continue; }   /* no cover from before the lapse is final */
        int back = 0;   /* the bands between gone for good */
        for (int v = 0; v < nbetween && !back; v++) back = s->last_seen[between[v].id] >= t;
        if (back) continue;
        return t;
    }
    return -1;
}

/* Steps 6 and 7, after the candidates of step 5 are confirmed. */
static int find_overgrows(an_band_series *s, caps *cp, const an_band_opts *o)
{
    const double eps = 1e-9;
    long long T = s->nsamples;
    int nmeet = s->nevents;
    char *pending = calloc((size_t)(s->nids ? s->nids : 1), 1), *faded = calloc((size_t)(s->nids ? s->nids : 1), 1);
    if (!pending || !faded) { free(pending); free(faded); return -1; }
    for (int id = 0; id < s->nids; id++) {
        long long tf = s->last_seen[id];
        if (tf >= T - 1) continue;
        const an_band *f = &s->last[id];
        if (lifetime(s, id) < o->min_life - eps) continue;
        const an_band_sample *nx = &s->samples[tf + 1];
        int taken = 0;
        for (int j = 0; j < nx->count && !taken; j++)
            taken = s->bands[nx->first + j].species == f->species && overlap(&s->bands[nx->first + j], f) > 0;
        if (taken) continue;   /* absorbed (step 5's business), not faded */
        faded[id] = 1;
        if (in_event(s, id)) continue;
        const an_band_sample *sm = &s->samples[tf];
        const an_band *at = s->bands + sm->first;
        int jf = -1;
        for (int j = 0; j < sm->count; j++)
            if (at[j].id == id) jf = j;
        long long best = -1;
        int bj = -1;
        for (int dir = -1; dir <= 1; dir += 2) {
            int j = jf + dir;
            while (j >= 0 && j < sm->count && at[j].species != f->species) j += dir;
            if (j < 0 || j >= sm->count) continue;
            int b0 = dir < 0 ? j + 1 : jf + 1, b1 = dir < 0 ? jf : j;
            if (b1 - b0 > 64) continue;   /* as merge tracks at most 64 vanished bands */
            an_band between[64];
            int nbw = 0;
            double glo = dir < 0 ? at[j].z_hi : f->z_hi, ghi = dir < 0 ? f->z_lo : at[j].z_lo;
            for (int v = b0; v < b1; v++) {
                between[nbw] = s->last[at[v].id];
                glo = fmin(glo, between[nbw].z_lo);
                ghi = fmax(ghi, between[nbw].z_hi);
                nbw++;
            }
            int pend = 0;
            long long t = overgrow_at(s, o, f, tf, &at[j], dir, between, nbw, glo, ghi, &pend);
            if (pend) pending[id] = 1;
            if (t >= 0 && (best < 0 || t < best)) { best = t; bj = j; }
        }
        if (best < 0) {
            if (pending[id]) s->unconfirmed++;
            continue;
        }
        const an_band *nb = &at[bj];
        int lo = bj < jf ? bj : jf, hi = bj < jf ? jf : bj;
        if (reserve((void **)&s->events, &cp->events, s->nevents + 1, sizeof *s->events) ||
            reserve((void **)&s->vanished, &cp->vanished, s->nvanished + (hi - lo), sizeof *s->vanished))
            goto oom;
        an_band_event *e = &s->events[s->nevents++];
        e->kind = AN_MERGE_OVERGROW;
        e->before = tf;
        e->after = best;
        e->species = f->species;
        e->id_a = at[lo].id;
        e->id_b = at[hi].id;
        e->id_merged = nb->id;
        e->z = 0.5 * (at[lo].z_hi + at[hi].z_lo);
        e->z_lo = at[lo].z_lo;
        e->z_hi = at[hi].z_hi;
        e->vanished_first = s->nvanished;
        e->nvanished = 0;
        for (int v = lo + 1; v < hi; v++) s->vanished[s->nvanished + e->nvanished++] = s->last[at[v].id];
        s->nvanished += e->nvanished;
    }
    if (s->nevents > nmeet) qsort(s->events, (size_t)s->nevents, sizeof *s->events, by_time);
    for (int i = 0; i < s->nevents; i++) s->events[i].number = i + 1;

    /* step 7, in order of the last sighting */
    double end = s->samples[T - 1].rev;
    for (long long t = 0; t < T - 1; t++) {
        for (int id = 0; id < s->nids; id++) {
            if (s->last_seen[id] != t || !faded[id] || pending[id] || in_event(s, id) ||
                !(end - s->samples[t].rev > o->gap + eps))
                continue;
            an_band_gone *g = realloc(s->gone, sizeof *g * (size_t)(s->ngone + 1));
            if (!g) goto oom;
            s->gone = g;
            g[s->ngone].band = s->last[id];
            g[s->ngone].last = t;
            g[s->ngone].lived = s->samples[t + 1].rev - s->samples[s->birth[id]].rev;
            s->ngone++;
        }
    }
    free(pending);
    free(faded);
    return 0;
oom:
    free(pending);
    free(faded);
    return -1;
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
        label_slices(r, vol, o, label);
        int nc = build_bands(r, label, o->min_width, cur);
        nc = keep_contrasted(r, vol, o, cur, nc, &s->last_excess, &s->last_excess_sigma, &s->last_excess_species);
        long long t = s->nsamples;
        if (reserve((void **)&s->samples, &cp.samples, t + 1, sizeof *s->samples) ||
            reserve((void **)&s->bands, &cp.bands, s->nbands + nc, sizeof *s->bands))
            goto oom;
        an_band_sample *ns = &s->samples[t];
        ns->profile = p;
        ns->step = r->profile_step[p];
        ns->rev = an_run_rev(r, r->profile_time[p]);
        ns->first = s->nbands;
        ns->count = nc;
        if (t == 0) {
            for (int j = 0; j < nc; j++)
                if ((cur[j].id = new_id(s, &cp, t)) < 0) goto oom;
        } else {
            const an_band_sample *ps = &s->samples[t - 1];
            if (link_bands(s, &cp, o, s->bands + ps->first, ps->count, cur, nc, t, ns->rev)) goto oom;
        }
        for (int j = 0; j < nc; j++) {
            s->last_seen[cur[j].id] = t;
            s->last[cur[j].id] = cur[j];
        }
        if (nc > 0) memcpy(s->bands + s->nbands, cur, sizeof *cur * (size_t)nc);
        s->nbands += nc;
        s->nsamples++;
    }
    if (s->nsamples == 0) {
        fprintf(stderr, "tumbler-analyze: %s: every profile is missing (their segment files are gone)\n", r->path);
        rc = AN_BAD_INPUT;
    }
    if (!rc) {
        confirm_events(s, o);
        if (find_overgrows(s, &cp, o)) goto oom;
    }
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
    free(s->last_seen);
    free(s->last);
    free(s->gone);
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
