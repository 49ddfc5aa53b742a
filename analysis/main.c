/* tumbler-analyze: the command line. One subcommand per product; each lives
 * in its own file (spacetime.c, profiles.c, radial.c). */
#include "analyze.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_main[] =
    "usage: tumbler-analyze COMMAND INPUT [options]\n"
    "\n"
    "INPUT is a run folder (its output/run.h5 is read) or an H5MD file.\n"
    "Each command writes OUT.png and OUT.csv (-o OUT; default: the command's name).\n"
    "\n"
    "commands:\n"
    "  spacetime INPUT                    axial space-time plot: majority species by volume per slice\n"
    "  profiles INPUT --at REV [--average N]\n"
    "                                     axial volume fractions per species, N samples ending at REV\n"
    "  radial INPUT --at REV [--average N] [--slice-width W]\n"
    "                                     volume fractions in slices parallel to the free surface;\n"
    "                                     prints the fitted dynamic angle of repose\n"
    "  render INPUT --at REV --view top|bottom|species:NAME|slices:Z1,Z2,... [--colours paper|rgb]\n"
    "                                     shaded, depth-correct sphere images of one frame\n"
    "  bands INPUT [--species-threshold F] [--min-width W] [--min-life N] [--min-after M]\n"
    "                                     axial bands over time and their merge events\n"
    "  merge INPUT --event K | --from REV1 --to REV2 --z Z1,Z2\n"
    "                                     where the particles of a band merge went (Fig. 11)\n"
    "  surface INPUT --species NAME       one species' axial volume fraction against time, a 3-D surface\n"
    "  report RUNDIR [-o DIR]             every product into one HTML page, DIR/index.html\n"
    "                                     (default RUNDIR/report); a failing product is shown as such\n"
    "\n"
    "`tumbler-analyze COMMAND --help` for one command; --version: the build and its libraries.\n"
    "Exit status: 0 success, 1 usage,\n"
    "2 bad input (missing dataset, wrong shape, no samples), 3 I/O error (output not writable).\n";

int an_parse(int argc, char **argv, int allowed, const char *usage, const char *dflt_out, an_opts *o)
{
    memset(o, 0, sizeof *o);
    o->out = dflt_out;
    o->at = -1;
    o->average = 10;
    o->slice_width = 1.0;
    int has_at = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        char *end = NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            return -1;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            if (!val) goto missing;
            o->out = val;
            i++;
        } else if ((allowed & AN_OPT_AT) && !strcmp(a, "--at")) {
            if (!val) goto missing;
            errno = 0;
            o->at = strtod(val, &end);
            if (errno || end == val || *end || !(o->at >= 0)) goto badval;
            has_at = 1;
            i++;
        } else if ((allowed & AN_OPT_AVERAGE) && !strcmp(a, "--average")) {
            if (!val) goto missing;
            errno = 0;
            long n = strtol(val, &end, 10);
            if (errno || end == val || *end || n < 1 || n > 1000000) goto badval;
            o->average = (int)n;
            i++;
        } else if ((allowed & AN_OPT_SLICE) && !strcmp(a, "--slice-width")) {
            if (!val) goto missing;
            errno = 0;
            o->slice_width = strtod(val, &end);
            if (errno || end == val || *end || !(o->slice_width > 0)) goto badval;
            i++;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "tumbler-analyze: unknown option %s\n%s", a, usage);
            return AN_USAGE;
        } else if (!o->input) {
            o->input = a;
        } else {
            fprintf(stderr, "tumbler-analyze: unexpected argument %s\n%s", a, usage);
            return AN_USAGE;
        }
        continue;
    missing:
        fprintf(stderr, "tumbler-analyze: %s needs a value\n%s", a, usage);
        return AN_USAGE;
    badval:
        fprintf(stderr, "tumbler-analyze: bad value for %s: %s\n%s", a, val, usage);
        return AN_USAGE;
    }
    if (!o->input) {
        fprintf(stderr, "tumbler-analyze: missing INPUT (a run folder or an H5MD file)\n%s", usage);
        return AN_USAGE;
    }
    if ((allowed & AN_OPT_AT) && !has_at) {
        fprintf(stderr, "tumbler-analyze: --at REV is required\n%s", usage);
        return AN_USAGE;
    }
    return AN_OK;
}

static const struct {
    const char *name;
    int (*run)(int, char **);
} commands[] = {
    {"spacetime", an_spacetime_main},
    {"profiles", an_profiles_main},
    {"radial", an_radial_main},
    {"render", an_render_main},
    {"bands", an_bands_main},
    {"merge", an_merge_main},
    {"surface", an_surface_main},
    {"report", an_report_main},
};

int an_version_main(void);

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage_main, stderr);
        return AN_USAGE;
    }
    if (argc == 3 && !strcmp(argv[1], "--h5-probe")) return an_h5_probe_main(argv[2]);  /* h5_probe.c */
    if (!strcmp(argv[1], "--version")) return an_version_main();  /* version.c */
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(usage_main, stdout);
        return AN_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name)) return commands[i].run(argc - 2, argv + 2);
    fprintf(stderr, "tumbler-analyze: unknown command %s\n%s", argv[1], usage_main);
    return AN_USAGE;
}
