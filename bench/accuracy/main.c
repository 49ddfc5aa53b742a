/* tumbler-accuracy: the programs of the accuracy study (docs/accuracy.md);
 * bench/accuracy/run.sh runs them all and rewrites the document's tables. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "study.h"

static const char usage[] =
    "usage: tumbler-accuracy headon [KN] | oblique | stiff      (CSV on stdout)\n"
    "       tumbler-accuracy drum SCENE SCRATCH SHORT.csv LONG.csv REVS\n"
    "       tumbler-accuracy plot CSV PNG XCOL YCOL TITLE YLABEL\n";

int main(int argc, char **argv)
{
    if (argc < 2) { fputs(usage, stderr); return 1; }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "headon") && argc <= 3) return study_headon(stdout, argc == 3 ? atof(argv[2]) : 1000.0);
    if (!strcmp(cmd, "oblique") && argc == 2) return study_oblique(stdout);
    if (!strcmp(cmd, "stiff") && argc == 2) return study_stiff(stdout);
    if (!strcmp(cmd, "drum") && argc == 7) {
        FILE *a = fopen(argv[4], "w"), *b = fopen(argv[5], "w");
        if (!a || !b) { perror("drum: output"); return 1; }
        int rc = study_drum(a, b, argv[2], argv[3], atof(argv[6]));
        fclose(a);
        fclose(b);
        return rc;
    }
    if (!strcmp(cmd, "plot") && argc == 8)
        return study_plot(argv[2], argv[3], argv[4], argv[5], argv[6], argv[7]);
    fputs(usage, stderr);
    return 1;
}
