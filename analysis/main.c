/* tumbler-analyze: the command line. One subcommand per product, each a
 * row of the product table (products.c) and its own file (spacetime.c,
 * profiles.c, ...); the options the products share are parsed here. */
#include "analyze.h"
#include "products.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_head[] =
    "usage: tumbler-analyze COMMAND INPUT [options]\n"
    "\n"
    "INPUT is a run folder (its output/run.h5 is read) or an H5MD file.\n"
    "Each command writes OUT.png and OUT.csv (-o OUT; default: the command's name).\n"
    "\n"
    "commands:\n";
static const char usage_tail[] =
    "\n"
    "`tumbler-analyze COMMAND --help` for one command; --version: the build and its libraries.\n"
    "Exit status: 0 success, 1 usage,\n"
    "2 bad input (missing dataset, wrong shape, no samples), 3 I/O error (output not writable).\n";

/* The main usage: the commands are the product table's rows. */
static void usage_main(FILE *f)
{
    fputs(usage_head, f);
    an_products_usage(f);
    fputs(usage_tail, f);
}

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

int an_version_main(void);

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage_main(stderr);
        return AN_USAGE;
    }
    if (argc == 3 && !strcmp(argv[1], "--h5-probe")) return an_h5_probe_main(argv[2]);  /* h5_probe.c */
    if (!strcmp(argv[1], "--version")) return an_version_main();  /* version.c */
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage_main(stdout);
        return AN_OK;
    }
    const an_product *p = an_product_find(argv[1]);
    if (p) return p->run(argc - 2, argv + 2);
    fprintf(stderr, "tumbler-analyze: unknown command %s\n", argv[1]);
    usage_main(stderr);
    return AN_USAGE;
}
