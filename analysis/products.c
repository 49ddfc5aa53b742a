/* The table of products (products.h): one row per command. */
#include "products.h"

#include "analyze.h"
#include "health.h"
#include "report_plan.h"

#include <string.h>

const an_product an_products[AN_NPRODUCTS] = {
    [AN_P_SPACETIME] = {
        "spacetime", "INPUT", "axial space-time plot: majority species by volume per slice",
        "usage: tumbler-analyze spacetime INPUT [-o OUT]\n"
        "Axial space-time plot from observables/axial_volume: OUT.png (default spacetime.png)\n"
        "and OUT.csv, one row per sample and slice: revolution, step, slice bounds, majority\n"
        "species and the volume fraction of each species.\n",
        an_spacetime_main, {1, 0, rp_section_spacetime}},
    [AN_P_PROFILES] = {
        "profiles", "INPUT --at REV [--average N]", "axial volume fractions per species, N samples ending at REV",
        "usage: tumbler-analyze profiles INPUT --at REV [--average N] [-o OUT]\n"
        "Axial volume fractions of each species per slice (observables/axial_volume),\n"
        "volume-weighted over the N samples (default 10) ending at the last sample at or\n"
        "before revolution REV. Writes OUT.png and OUT.csv (default profiles.*).\n",
        an_profiles_main, {2, 0, rp_section_profiles}},
    [AN_P_RADIAL] = {
        "radial", "INPUT --at REV [--average N] [--slice-width W]",
        "volume fractions in slices parallel to the free surface;\nprints the fitted dynamic angle of repose",
        "usage: tumbler-analyze radial INPUT --at REV [--average N] [--slice-width W] [-o OUT]\n"
        "Volume fractions of each species in slices parallel to the free surface (whose slope\n"
        "is fitted on its inner 2/3), by distance from the axis, over the N frames (default 10)\n"
        "ending at the last frame at or before revolution REV; W the slice width (default 1).\n"
        "Prints the fitted dynamic angle of repose. Writes OUT.png, OUT.csv (default radial.*).\n",
        an_radial_main, {3, 0, rp_section_radial}},
    [AN_P_RENDER] = {
        "render", "INPUT --at REV --view top|bottom|species:NAME|slices:Z1,Z2,... [--colours palette|paper|rgb]",
        "shaded, depth-correct sphere images of one frame",
        "usage: tumbler-analyze render INPUT --at REV --view VIEW [--colours palette|paper|rgb] [-o OUT]\n"
        "Shaded, depth-correct sphere images of the last frame at or before revolution REV.\n"
        "VIEW: top (looking down, along -y), bottom (looking up, along +y), species:NAME (that\n"
        "species alone, from above), slices:Z1,Z2,... (slabs one largest diameter thick centred\n"
        "at each z, seen along the axis, side by side). Colours: palette (the plots' colour-\n"
        "blind-safe Okabe-Ito: b vermillion, m bluish green, s blue; the default), paper (b\n"
        "copper, m silver, s gold, Fig. 8) or rgb (b red, m green, s blue). Writes OUT.png and OUT.csv\n"
        "(visible particles per species; default render.*); top, bottom and species views\n"
        "also OUT-axial.csv (the seen composition per 1 d of the axis).\n",
        an_render_main, {5, 0, rp_section_render}},
    /* bands and merge (bands.c, merge.c) keep their usage in their files for now */
    [AN_P_BANDS] = {
        "bands", "INPUT [--species-threshold F] [--min-width W] [--min-life N] [--min-after M]",
        "axial bands over time and their merge events", NULL, an_bands_main, {6, 0, rp_section_bands}},
    [AN_P_MERGE] = {
        "merge", "INPUT --event K | --from REV1 --to REV2 --z Z1,Z2",
        "where the particles of a band merge went (Fig. 11)", NULL, an_merge_main, {7, 1, rp_section_merge}},
    [AN_P_SURFACE] = {
        "surface", "INPUT --species NAME", "one species' axial volume fraction against time, a 3-D surface",
        "usage: tumbler-analyze surface INPUT --species NAME [-o OUT]\n"
        "The volume fraction of species NAME in each axial slice against time\n"
        "(observables/axial_volume) as a 3-D surface with a colour bar: OUT.png (default\n"
        "surface-NAME.png) and OUT.csv, one row per sample and slice: revolution, step,\n"
        "slice bounds, phi_NAME. The picture bins time into at most 300 columns.\n",
        an_surface_main, {4, 0, rp_section_surface}},
    [AN_P_HEALTH] = {
        "health", "INPUT", "energy residual, largest overlap, contacts per revolution;\nprints a verdict",
        "usage: tumbler-analyze health INPUT [-o OUT]\n"
        "The run's per-revolution scalars (observables/energy_residual, max_overlap,\n"
        "pair_contacts, wall_contacts): OUT.csv with every sample, OUT.png with the three\n"
        "against revolutions (default health.*), and a verdict: the largest |residual| against\n"
        "0.2 (the stress matrix's stable runs) and the blow-up guard's 1, the largest overlap\n"
        "against 0.45 d (half the guard) and the guard's 0.9 d.\n",
        an_health_main, {8, 0, rp_section_health}},
    /* the report itself (report.c): in no report */
    [AN_P_REPORT] = {
        "report", "RUNDIR [-o DIR] [--length-mm X]",
        "every product into one HTML page, DIR/index.html\n(default RUNDIR/report); a failing product is shown as such",
        NULL, an_report_main, {0, 0, NULL}},
};

const an_product *an_product_find(const char *name)
{
    for (int i = 0; i < AN_NPRODUCTS; i++)
        if (!strcmp(an_products[i].name, name)) return &an_products[i];
    return NULL;
}

#define SUMMARY_COLUMN 37

void an_products_usage(FILE *f)
{
    for (int i = 0; i < AN_NPRODUCTS; i++) {
        const an_product *p = &an_products[i];
        int n = fprintf(f, "  %s %s", p->name, p->synopsis);
        if (n >= SUMMARY_COLUMN) {   /* a long synopsis: the summary on the next line */
            fputc('\n', f);
            n = 0;
        }
        for (const char *s = p->summary; *s;) {
            size_t len = strcspn(s, "\n");
            fprintf(f, "%*s%.*s\n", SUMMARY_COLUMN - n, "", (int)len, s);
            n = 0;
            s += len + (s[len] == '\n');
        }
    }
}
