/* The species colours of every picture tumbler-analyze makes: the plots
 * (PLplot, plot.c) and the sphere renders (render.c) take them from this
 * one table. Okabe & Ito's colour-blind-safe palette ("Color Universal
 * Design", 2002): distinguishable under protanopia, deuteranopia and
 * tritanopia, and in grey by lightness. b, m, s keep the paper's
 * red / green / blue order (MODEL.md, Figs. 1, 5) in its nearest members:
 * vermillion, bluish green, blue. Other species names get the remaining
 * members in index order. */
#ifndef AN_PALETTE_H
#define AN_PALETTE_H

/* The paper's three species. */
#define AN_PALETTE_B {213, 94, 0}       /* vermillion */
#define AN_PALETTE_M {0, 158, 115}      /* bluish green */
#define AN_PALETTE_S {0, 114, 178}      /* blue */
/* Any other species c: AN_PALETTE_OTHER[c % 5]. */
#define AN_PALETTE_OTHER {{230, 159, 0}, {86, 180, 233}, {204, 121, 167}, {240, 228, 66}, {120, 120, 120}}
#define AN_PALETTE_NOTHER 5

/* Not a species: a sample or slice with no data (space-time plot). */
#define AN_PALETTE_NODATA {200, 200, 200}

#endif
