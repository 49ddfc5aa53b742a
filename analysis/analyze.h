/* tumbler-analyze: what a physicist studies, from a run's output (or any
 * H5MD file with particles/all/{position,species,diameter}).
 * Data flows one way: the engine's files -> this program; it shares no code
 * with the engine except the zstd filter (engine/io/h5zstd.c). */
#ifndef AN_ANALYZE_H
#define AN_ANALYZE_H

#include "axial.h"

#include <stddef.h>
#include <stdint.h>

/* Exit statuses, as the engine's (README.md). */
enum { AN_OK = 0, AN_USAGE = 1, AN_BAD_INPUT = 2, AN_IO = 3 };

#define AN_MAX_SPECIES 16

/* One opened output file. Nothing bulky is held: profiles and frames are
 * read one sample at a time (an_run_profile, an_run_frame). */
typedef struct {
    char path[4096];
    long long file;           /* hid_t */
    double dt, omega;         /* root attributes; omega <= 0: unknown */
    int nspecies;
    char species[AN_MAX_SPECIES][32];

    /* particles/all (frames); nparticles = 0 if the file has none */
    long long nparticles;
    int *species_of;          /* N */
    double *diameter;         /* N */
    double box[3];            /* box/edges: D, D, L (0 if absent) */
    long long nframes;
    long long *frame_step;    /* nframes */
    double *frame_time;

    /* observables/axial_volume; nprofiles = 0 if absent */
    long long nprofiles;
    int nslices;
    double slice_width;
    long long *profile_step;
    double *profile_time;
    /* a run folder's earlier profiles (record_join.c): samples 0..nrecords-1
     * come from RUNDIR/records.h5, the rest from run.h5 */
    long long records_file;   /* hid_t, -1 if none */
    long long nrecords;
    /* no observables/axial_volume but frames (another code's H5MD): profile
     * t is computed from frame t (axial.c) in slices of AN_FRAME_SLICE_WIDTH */
    int profiles_from_frames;
    float *frame_buf;         /* 3N, its frame */
    double *z_buf;            /* N, its axial positions */
} an_run;

/* The slice width of profiles computed from frames: 1 length unit, the
 * engine's default [output] slice_width. */
#define AN_FRAME_SLICE_WIDTH 1.0

/* Opens RUNDIR (-> RUNDIR/output/run.h5) or an H5MD file. Returns AN_OK or
 * AN_BAD_INPUT with a message on stderr naming the file and dataset. */
int an_run_open(an_run *r, const char *path);
/* Opens every object of the HDF5 file at path in a child process: AN_OK,
 * or AN_BAD_INPUT (with a message) if HDF5 dies decoding it (h5_probe.c). */
int an_h5_probe(const char *path);
/* The child's side: `tumbler-analyze --h5-probe PATH` (0, or 1 if the file
 * does not open; it dies if HDF5 does). */
int an_h5_probe_main(const char *path);
void an_run_close(an_run *r);

/* record_join.c: prepends RUNDIR/records.h5's profiles from before run.h5's
 * first (if the file exists); reads one of them; closes it. */
int an_records_join(an_run *r, const char *rundir);
int an_records_profile(const an_run *r, long long t, double *vol);
void an_records_close(an_run *r);
/* A run folder with records.h5 and no recorded segment: path := records.h5, 1. */
int an_records_only(const char *rundir, char *path, size_t n);

/* Revolutions elapsed at time t: t * omega / 2 pi; with no omega, t itself. */
double an_run_rev(const an_run *r, double t);
const char *an_run_rev_unit(const an_run *r);

/* Requirements, each with a clear message: AN_OK or AN_BAD_INPUT. Profiles
 * computed from frames are there, with a note on stderr saying so. */
int an_run_need_profiles(const an_run *r, const char *product);
int an_run_need_frames(const an_run *r, const char *product);

/* Profile t: vol[c * nslices + k], solid volume of species c in slice k
 * (recorded, or computed from frame t: profiles_from_frames). Returns AN_OK, AN_BAD_INPUT (unreadable), or 1 if the sample is missing
 * (NaN: its segment file is gone). */
int an_run_profile(const an_run *r, long long t, double *vol);
/* Frame t: pos[3p + i] as stored (float32). Same returns. */
int an_run_frame(const an_run *r, long long t, float *pos);

/* Sample selection for --at REV --average N: the last sample at or before
 * REV (to within one step), and the up-to-n samples ending there. Returns
 * the index of the first; *last set; -1 with a message if none. */
long long an_select(const an_run *r, const double *time, long long nsamples,
                    double at_rev, int n, long long *last, const char *what);

/* Species colours (palette.c, palette.h: Okabe-Ito; b vermillion, m bluish
 * green, s blue); others by index. */
void an_species_rgb(const an_run *r, int c, int rgb[3]);

/* Plot helpers (plot.c): a PNG page through PLplot's pngcairo device with
 * graphics antialiasing off, so that filled cells keep their exact colour. */
int an_plot_begin(const char *png, int width, int height);
void an_plot_end(void);
/* cmap0 index 2 + c is species c's colour after an_plot_species_colours. */
void an_plot_species_colours(const an_run *r);
void an_plot_legend(const an_run *r, int boxes);

/* A slice whose solid volume, summed over the averaging window, is under
 * this many d^3 has a sampling noise 1/sqrt(V) above 0.1 in its fractions
 * (the noise measured for bands, docs/analysis.md): profiles and radial mark
 * it `sparse` in the CSV and leave it out of the plot. */
#define AN_MIN_SLICE_VOLUME 100.0
/* Draws y(x) as lines through the points with keep[i] set only, broken
 * where a point is left out. */
void an_plot_kept_line(int n, const double *x, const double *y, const char *keep);

/* Output files: OUT.png and OUT.csv from a prefix. */
int an_out_paths(const char *prefix, char *png, char *csv, size_t n);

/* Products; argv after the subcommand name. Return an exit status. */
int an_spacetime_main(int argc, char **argv);
int an_profiles_main(int argc, char **argv);
int an_radial_main(int argc, char **argv);
int an_render_main(int argc, char **argv);
int an_bands_main(int argc, char **argv);
int an_merge_main(int argc, char **argv);
int an_surface_main(int argc, char **argv);
int an_report_main(int argc, char **argv);

/* Command-line options shared by the products (main.c). */
enum { AN_OPT_AT = 1, AN_OPT_AVERAGE = 2, AN_OPT_SLICE = 4 };
typedef struct {
    const char *input;        /* RUNDIR or FILE.h5 */
    const char *out;          /* output prefix: OUT.png, OUT.csv */
    double at;                /* --at REV */
    int average;              /* --average N (default 10) */
    double slice_width;       /* --slice-width W (radial; default 1) */
} an_opts;

/* Parses argv (after the subcommand) for the options in `allowed`; prints
 * usage on --help (returns -1: exit 0) or on error (returns AN_USAGE). */
int an_parse(int argc, char **argv, int allowed, const char *usage, const char *dflt_out, an_opts *o);

/* The plot area in normalised page coordinates (every product's PNG). */
#define AN_VP_XMIN 0.10
#define AN_VP_XMAX 0.82
#define AN_VP_YMIN 0.14
#define AN_VP_YMAX 0.90

#endif
