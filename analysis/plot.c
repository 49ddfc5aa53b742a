/* PLplot pages: PNG through the pngcairo device. Graphics antialiasing is
 * off so that a filled cell has exactly its species' colour (the space-time
 * test decodes the pixels); text stays antialiased. */
#include "analyze.h"
#include "palette.h"

#include <plplot.h>
#include <stdio.h>

int an_plot_begin(const char *png, int width, int height)
{
    FILE *f = fopen(png, "wb");    /* PLplot would exit() on an unwritable file */
    if (!f) {
        perror(png);
        return AN_IO;
    }
    fclose(f);
    char geom[64];
    snprintf(geom, sizeof geom, "%dx%d", width, height);
    plsetopt("geometry", geom);
    plsetopt("drvopt", "graphics_anti_aliasing=1");
    plsdev("pngcairo");
    plsfnam(png);
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);           /* axes and labels black */
    plinit();
    pladv(0);
    plschr(0, 0.8);
    return AN_OK;
}

void an_plot_end(void)
{
    plend();
}

void an_plot_species_colours(const an_run *r)
{
    for (int c = 0; c < r->nspecies && 2 + c < 16; c++) {
        int rgb[3];
        an_species_rgb(r, c, rgb);
        plscol0(2 + c, rgb[0], rgb[1], rgb[2]);
    }
    static const int nodata[3] = AN_PALETTE_NODATA;
    plscol0(15, nodata[0], nodata[1], nodata[2]);   /* no data */
}

/* A legend outside the plot, on the right: coloured boxes (spacetime) or
 * lines (profiles, radial). */
void an_plot_legend(const an_run *r, int boxes)
{
    int n = r->nspecies;
    PLINT opt[AN_MAX_SPECIES], col[AN_MAX_SPECIES], tcol[AN_MAX_SPECIES], pat[AN_MAX_SPECIES], sty[AN_MAX_SPECIES];
    PLINT snum[AN_MAX_SPECIES];
    PLFLT scale[AN_MAX_SPECIES], width[AN_MAX_SPECIES], lw[AN_MAX_SPECIES], sscale[AN_MAX_SPECIES];
    const char *text[AN_MAX_SPECIES], *sym[AN_MAX_SPECIES];
    for (int c = 0; c < n; c++) {
        opt[c] = boxes ? PL_LEGEND_COLOR_BOX : PL_LEGEND_LINE;
        col[c] = 2 + c;
        tcol[c] = 1;
        pat[c] = 0;
        sty[c] = 1;
        snum[c] = 0;
        scale[c] = 1.0;
        width[c] = 1;
        lw[c] = 3;
        sscale[c] = 1;
        text[c] = r->species[c];
        sym[c] = "";
    }
    PLFLT w, h;
    pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.02, 0.0, 0.06,
             0, 1, 1, 0, 0, n, opt, 1.0, 1.0, 2.0, 0.0, tcol, text,
             col, pat, scale, width, col, sty, lw, col, sscale, snum, sym);
}

/* Under LeakSanitizer (the sanitizer build of the tests): PLplot, its cairo
 * driver and the font stack below it (pango, fontconfig, glib, ltdl's module
 * loading) keep allocations for the life of the process that plend() does
 * not free. They are not ours; the runtime reads this hook at start. */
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

void an_plot_kept_line(int n, const double *x, const double *y, const char *keep)
{
    for (int i = 0; i < n;) {
        if (!keep[i]) { i++; continue; }
        int j = i;
        while (j + 1 < n && keep[j + 1]) j++;
        if (j > i) plline(j - i + 1, x + i, y + i);
        else plpoin(1, x + i, y + i, 1);   /* a lone point */
        i = j + 1;
    }
}
