/* Axial bands and their merge events (band_track.c), from the axial volume
 * profiles; used by `bands` (bands.c) and `merge` (merge.c). The rules are
 * in docs/analysis.md ("bands"). */
#ifndef AN_BANDS_H
#define AN_BANDS_H

#include "analyze.h"

#include <stdio.h>

/* One band at one sample: a run of slices of one majority species. */
typedef struct {
    int species;
    int id;                   /* kept from sample to sample by overlap */
    int k_lo, k_hi;           /* its slices, inclusive */
    double z_lo, z_hi;        /* d */
} an_band;

typedef struct {
    long long profile;        /* index in observables/axial_volume */
    long long step;
    double rev;
    long long first;          /* its bands: bands[first .. first + count) */
    int count;
} an_band_sample;

/* The two kinds of merge event (docs/analysis.md, "bands"). */
enum {
    AN_MERGE_MEET = 0,        /* two bands that coexist become one as the bands between vanish */
    AN_MERGE_OVERGROW = 1     /* one fades into the mixed bed; its neighbour of its species grows over
                                 the gap to its place */
};

/* Two bands of one species (a below b) become one (merged) between samples
 * before and after, as the bands between them vanish. An overgrow: the
 * faded band was last seen at `before`, the neighbour (merged) covers the
 * gap to its place from `after` on. */
typedef struct {
    int number;               /* 1.. in time order */
    int kind;                 /* AN_MERGE_MEET or AN_MERGE_OVERGROW */
    long long before, after;  /* indices into an_band_series.samples */
    int species;
    int id_a, id_b, id_merged;
    double z;                 /* the middle of the gap between a and b, at `before` */
    double z_lo, z_hi;        /* a's z_lo .. b's z_hi, at `before` */
    long long vanished_first; /* the vanished bands at `before` (overgrow: where last seen):
                                 vanished[first .. first + n) */
    int nvanished;
} an_band_event;

/* A vanished band: it lived min_life, faded into the mixed bed (no band of
 * its species took its place at the next sample), was unseen for more than
 * the gap by the end, and no neighbour of its species grew over its place
 * (it is in no merge event). */
typedef struct {
    an_band band;             /* its last extent */
    long long last;           /* the sample index where it was last seen */
    double lived;             /* revolutions, from its first sample to the one after its last */
} an_band_gone;

typedef struct {
    double threshold;         /* a slice's majority needs this volume fraction (0: plain majority) */
    double contrast;          /* a slice's species excess over the bed's mix, in units of the
                                 sampling noise AN_BAND_NOISE / sqrt(V); 0: plain majority */
    double min_width;         /* d; narrower bands are absorbed (below) */
    double min_life;          /* revolutions a vanishing band must have lived for a merge event */
    double min_after;         /* revolutions the merged band must then stay whole across the gap */
    double gap;               /* revolutions a band may be unseen and keep its id */
} an_band_opts;

/* The sampling noise of a species' volume fraction in a slice of solid
 * volume V in a mixed bed is AN_BAND_NOISE / sqrt(V / d^3): the largest
 * measured (docs/analysis.md, "bands"). */
#define AN_BAND_NOISE 1.0

typedef struct {
    an_band *bands;
    long long nbands;
    an_band_sample *samples;
    long long nsamples;
    an_band_event *events;
    int nevents;
    an_band *vanished;
    long long nvanished;
    long long *birth;         /* per id: the sample index where it appeared */
    long long *last_seen;     /* per id: the last sample index where it was */
    an_band *last;            /* per id: its extent there */
    int nids;
    long long missing;        /* profiles left out: their segment file is gone */
    an_band_gone *gone;       /* the vanished bands, in order of their last sighting */
    int ngone;
    int unconfirmed;          /* merges too close to the end to be confirmed by min_after (not events) */
    int candidates;           /* merges seen before the finality rules (flickers, dips, repeats) */
    /* the segregation at the last sample: the largest species excess over the
     * bed's mix in any slice, that species, and that excess in noise units */
    double last_excess, last_excess_sigma;
    int last_excess_species;
} an_band_series;

void an_band_opts_default(an_band_opts *o);
/* Streams every profile of r; AN_OK, AN_BAD_INPUT (unreadable, none left)
 * or AN_IO (memory). */
int an_bands_track(const an_run *r, const an_band_opts *o, an_band_series *s);
void an_bands_free(an_band_series *s);

/* The band of sample s with this id, or NULL. */
const an_band *an_bands_find(const an_band_series *s, long long sample, int id);
/* The last sample whose revolution is at or before rev (to a step); -1 if none. */
long long an_bands_sample_at(const an_run *r, const an_band_series *s, double rev);

/* One line on stdout-like out: the largest species contrast at the last
 * sample, and "not yet segregated" when no band reaches the contrast. */
void an_bands_print_segregation(FILE *out, const an_run *r, const an_band_series *s, const an_band_opts *o);

/* The band options (--species-threshold, --min-width, --min-life, --min-after) of
 * `bands` and `merge`; the other arguments are copied to rest. AN_OK or
 * AN_USAGE (message printed with usage_text). */
int an_bands_parse(int argc, char **argv, const char *usage_text, an_band_opts *o, char **rest, int *nrest);

#endif
