/* Work-precision plots of the study's CSV files: |error| against cost, both
 * logarithmic, one line per method (PLplot, PNG through pngcairo). */
#include <math.h>
#include <plplot.h>
#include <stdlib.h>
#include <string.h>

#include "study.h"

#define MAXROWS 512
#define MAXSERIES 16

typedef struct series {
    char label[32];
    PLFLT x[MAXROWS], y[MAXROWS];
    int n;
} series;

static int column_of(char *header, const char *name)
{
    int k = 0;
    for (char *tok = strtok(header, ",\n"); tok; tok = strtok(NULL, ",\n"), k++)
        if (!strcmp(tok, name)) return k;
    return -1;
}

int study_plot(const char *csv, const char *png, const char *xcol, const char *ycol,
               const char *title, const char *ylabel)
{
    FILE *f = fopen(csv, "r");
    if (!f) { perror(csv); return 1; }
    char line[1024], h1[1024], h2[1024];
    if (!fgets(line, sizeof line, f)) { fclose(f); fprintf(stderr, "%s: empty\n", csv); return 1; }
    strcpy(h1, line);
    strcpy(h2, line);
    int cx = column_of(h1, xcol), cy = column_of(h2, ycol);
    if (cx < 0 || cy < 0) {
        fclose(f);
        fprintf(stderr, "%s: no column %s or %s\n", csv, xcol, ycol);
        return 1;
    }
    static series ser[MAXSERIES];
    int ns = 0;
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    while (fgets(line, sizeof line, f)) {
        char *fields[32];
        int nf = 0;
        for (char *tok = strtok(line, ",\n"); tok && nf < 32; tok = strtok(NULL, ",\n")) fields[nf++] = tok;
        if (nf <= cx || nf <= cy) continue;
        double x = atof(fields[cx]), y = fabs(atof(fields[cy]));
        if (!(x > 0) || !(y > 0) || !isfinite(x) || !isfinite(y)) continue;
        int s = 0;
        while (s < ns && strcmp(ser[s].label, fields[0])) s++;
        if (s == ns) {
            if (ns == MAXSERIES) continue;
            snprintf(ser[ns].label, sizeof ser[ns].label, "%s", fields[0]);
            ser[ns++].n = 0;
        }
        if (ser[s].n < MAXROWS) {
            ser[s].x[ser[s].n] = log10(x);
            ser[s].y[ser[s].n] = log10(y);
            ser[s].n++;
        }
        xmin = fmin(xmin, log10(x)); xmax = fmax(xmax, log10(x));
        ymin = fmin(ymin, log10(y)); ymax = fmax(ymax, log10(y));
    }
    fclose(f);
    if (!ns) { fprintf(stderr, "%s: nothing to plot\n", csv); return 1; }
    FILE *t = fopen(png, "wb");    /* PLplot would exit() on an unwritable file */
    if (!t) { perror(png); return 1; }
    fclose(t);
    plsetopt("geometry", "900x600");
    plsdev("pngcairo");
    plsfnam(png);
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);
    static const int rgb[][3] = {{220, 50, 32}, {0, 90, 181}, {0, 150, 60}, {230, 150, 0},
                                 {120, 40, 160}, {90, 90, 90}, {0, 170, 190}, {200, 0, 130}};
    for (int k = 0; k < 8; k++) plscol0(2 + k, rgb[k][0], rgb[k][1], rgb[k][2]);
    plinit();
    plschr(0, 0.8);
    pladv(0);
    plvpor(0.1, 0.66, 0.12, 0.9);
    plwind(xmin - 0.1, xmax + 0.1, ymin - 0.2, ymax + 0.2);
    plcol0(1);
    plbox("bclnst", 0, 0, "bclnstv", 0, 0);
    pllab(strcmp(xcol, "cpu_s") ? xcol : "CPU seconds", ylabel, title);
    PLINT opt[MAXSERIES], col[MAXSERIES], tcol[MAXSERIES], pat[MAXSERIES], sty[MAXSERIES], snum[MAXSERIES];
    PLFLT scl[MAXSERIES], wid[MAXSERIES], lw[MAXSERIES], ssc[MAXSERIES];
    const char *text[MAXSERIES], *sym[MAXSERIES];
    for (int s = 0; s < ns; s++) {
        plcol0(2 + s % 8);
        plwidth(2);
        plline(ser[s].n, ser[s].x, ser[s].y);
        plpoin(ser[s].n, ser[s].x, ser[s].y, 17);
        opt[s] = PL_LEGEND_LINE | PL_LEGEND_SYMBOL;
        col[s] = 2 + s % 8; tcol[s] = 1; pat[s] = 0; sty[s] = 1; snum[s] = 1;
        scl[s] = 1; wid[s] = 1; lw[s] = 2; ssc[s] = 1;
        text[s] = ser[s].label;
        sym[s] = "#(728)";
    }
    PLFLT w, h;
    plcol0(1);
    pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.02, 0.0, 0.06, 0, 1, 1, 0, 0, ns, opt,
             0.8, 1.0, 2.0, 0.0, tcol, text, col, pat, scl, wid, col, sty, lw, col, ssc, snum, sym);
    plend();
    return 0;
}

/* Under LeakSanitizer: PLplot, its cairo driver and the font stack keep
 * allocations for the life of the process that plend() does not free; they
 * are not ours (the same list as analysis/plot.c). */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libplplot.so\n"
           "leak:plplot5.15.0/drivers/cairo.so\n"
           "leak:libpango-1.0.so\n"
           "leak:libpangocairo-1.0.so\n"
           "leak:libpangoft2-1.0.so\n"
           "leak:libfontconfig.so\n"
           "leak:libglib-2.0.so\n"
           "leak:libltdl.so\n";
}
