/* Species colours (palette.h) for plots and renders alike. */
#include "analyze.h"
#include "palette.h"

#include <string.h>

void an_species_rgb(const an_run *r, int c, int rgb[3])
{
    static const int b[3] = AN_PALETTE_B, m[3] = AN_PALETTE_M, s[3] = AN_PALETTE_S;
    static const int other[AN_PALETTE_NOTHER][3] = AN_PALETTE_OTHER;
    const char *nm = r->species[c];
    const int *v = !strcmp(nm, "b") ? b : !strcmp(nm, "m") ? m : !strcmp(nm, "s") ? s : other[c % AN_PALETTE_NOTHER];
    for (int i = 0; i < 3; i++) rgb[i] = v[i];
}
