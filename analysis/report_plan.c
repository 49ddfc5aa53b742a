/* The report's sections, product by product (the `report` column of
 * products.c): each adds its section(s) to the plan with their title,
 * caption and command line, or says why it is not run. */
#include "report_plan.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

rp_product *rp_plan_add(rp_plan *plan, const char *name, const char *title, const char *caption)
{
    if (plan->n >= plan->max) return NULL;
    rp_product *p = &plan->list[plan->n++];
    memset(p, 0, sizeof *p);
    rp_format(p->name, sizeof p->name, "%s", name);
    rp_format(p->title, sizeof p->title, "%s", title);
    snprintf(p->caption, sizeof p->caption, "%s", caption);
    return p;
}

void rp_plan_sections(rp_plan *plan, int after)
{
    for (int place = 1; place <= AN_NPRODUCTS; place++)
        for (int i = 0; i < AN_NPRODUCTS; i++) {
            const an_report_section *s = &an_products[i].report;
            if (s->place == place && s->after == after && s->plan) s->plan(plan);
        }
}

/* cmd RUNDIR [extra...] -o NAME */
static void product_args(rp_product *p, const char *cmd, const char *rundir, const char *const *extra)
{
    rp_product_arg(p, cmd);
    rp_product_arg(p, rundir);
    for (; extra && *extra; extra++) rp_product_arg(p, *extra);
    rp_product_arg(p, "-o");
    rp_product_arg(p, p->name);
}

/* A species name usable in a file name. */
static void file_safe(const char *s, char *buf, size_t n)
{
    size_t j = 0;
    for (; *s && j + 1 < n; s++)
        buf[j++] = (char)((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
                                  *s == '-' || *s == '_'
                              ? *s
                              : '_');
    buf[j] = 0;
}

static const char no_frames[] = "not run: the run has no frames (particles/all/position); a scene records them with "
                                "[output] frame_every (docs/output.md)";

static const char *no_samples(const rp_plan *plan)
{
    return plan->id->nprofiles > 0 ? "not run: the time of every sample is missing (segment files gone?)"
                                   : "not run: the run has no samples yet (has it advanced?)";
}

void rp_section_spacetime(rp_plan *plan)
{
    rp_product *p = rp_plan_add(plan, "spacetime", "Axial space-time plot (Figs. 1, 5)",
                                "Majority species by volume in each axial slice against time, in the colour-blind-"
                                "safe palette of every figure: b vermillion, m bluish green, s blue; grey: no data.");
    if (p) product_args(p, "spacetime", plan->rundir, NULL);
}

void rp_section_profiles(rp_plan *plan)
{
    rp_product *p = rp_plan_add(plan, "profiles", "Axial volume fractions (Figs. 2, 6)",
                                "Volume fraction of each species per axial slice, volume-weighted over the ten "
                                "samples ending at the last revolution with a frame.");
    if (!p) return;
    if (plan->lastp[0])
        product_args(p, "profiles", plan->rundir, (const char *const[]){"--at", plan->lastp, "--average", "10", NULL});
    else
        p->not_run = no_samples(plan);
}

void rp_section_radial(rp_plan *plan)
{
    rp_product *p = rp_plan_add(plan, "radial", "Radial segregation (Figs. 4, 9)",
                                "Volume fractions in slices parallel to the free surface, by distance from the "
                                "axis, over the ten frames ending at LAST; the surface slope fitted on its inner "
                                "2/3 gives the dynamic angle of repose.");
    if (!p) return;
    if (plan->last[0])
        product_args(p, "radial", plan->rundir, (const char *const[]){"--at", plan->last, "--average", "10", NULL});
    else
        p->not_run = no_frames;
}

/* One section per species. */
void rp_section_surface(rp_plan *plan)
{
    const rp_identity *id = plan->id;
    for (int c = 0; c < id->nspecies; c++) {
        char nm[64], safe[40], title[128], cap[256];
        file_safe(id->species[c], safe, sizeof safe);
        snprintf(nm, sizeof nm, "surface-%s", safe);
        snprintf(title, sizeof title, "Axial distribution of %s against time (Fig. 3)", id->species[c]);
        snprintf(cap, sizeof cap, "Volume fraction of %s in each axial slice (height and colour) against "
                 "revolutions.", id->species[c]);
        rp_product *p = rp_plan_add(plan, nm, title, cap);
        if (p) product_args(p, "surface", plan->rundir, (const char *const[]){"--species", id->species[c], NULL});
    }
}

/* The configuration at LAST: from above, from below, each species alone,
 * three cross-sections; each image with its own caption. */
void rp_section_render(rp_plan *plan)
{
    enum { MAX_VIEWS = 24 };
    const rp_identity *id = plan->id;
    char views[MAX_VIEWS][96], vnames[MAX_VIEWS][64], vtitles[MAX_VIEWS][128], vcaps[MAX_VIEWS][320];
    const char *at = plan->last[0] ? plan->last : "LAST";
    int nv = 0;
    snprintf(views[nv], sizeof views[0], "top");
    snprintf(vnames[nv], sizeof vnames[0], "render-top");
    snprintf(vtitles[nv], sizeof vtitles[0], "The bed seen from above (Figs. 7, 10)");
    rp_format(vcaps[nv++], sizeof vcaps[0], "The free surface at revolution %s, looking down (along -y): the "
              "axis z runs left to right.", at);
    snprintf(views[nv], sizeof views[0], "bottom");
    snprintf(vnames[nv], sizeof vnames[0], "render-bottom");
    snprintf(vtitles[nv], sizeof vtitles[0], "The bed seen from below, through the wall (Fig. 8)");
    rp_format(vcaps[nv++], sizeof vcaps[0], "The particles against the curved wall at revolution %s, looking up "
              "(along +y) through a transparent drum: not a mirror image of the view from above.", at);
    for (int c = 0; c < id->nspecies && nv < 20; c++) {
        char safe[40];
        file_safe(id->species[c], safe, sizeof safe);
        snprintf(views[nv], sizeof views[0], "species:%s", id->species[c]);
        snprintf(vnames[nv], sizeof vnames[0], "render-species-%s", safe);
        snprintf(vtitles[nv], sizeof vtitles[0], "Species %s alone", id->species[c]);
        rp_format(vcaps[nv++], sizeof vcaps[0], "Only the %s particles at revolution %s, from above, the other "
                  "species transparent: where %s lies along the axis inside the bed.", id->species[c], at,
                  id->species[c]);
    }
    {
        char a[32], b[32], c3[32];
        snprintf(a, sizeof a, "%.6g", id->length / 4);
        snprintf(b, sizeof b, "%.6g", id->length / 2);
        snprintf(c3, sizeof c3, "%.6g", 3 * id->length / 4);
        rp_format(views[nv], sizeof views[0], "slices:%s,%s,%s", a, b, c3);
        snprintf(vnames[nv], sizeof vnames[0], "render-slices");
        snprintf(vtitles[nv], sizeof vtitles[0], "Cross-sections at z = L/4, L/2, 3L/4");
        rp_format(vcaps[nv++], sizeof vcaps[0], "Slabs one largest diameter thick centred at z = %s, %s and %s d "
                  "at revolution %s, seen along the axis: the radial core.", a, b, c3, at);
    }
    for (int v = 0; v < nv; v++) {
        char cap[768];
        rp_format(cap, sizeof cap, "%s Shaded spheres in the palette of the plots: b vermillion, m bluish "
                  "green, s blue.", vcaps[v]);
        rp_product *p = rp_plan_add(plan, vnames[v], vtitles[v], cap);
        if (!p) break;
        if (plan->last[0])
            product_args(p, "render", plan->rundir, (const char *const[]){"--at", plan->last, "--view", views[v], NULL});
        else
            p->not_run = no_frames;
    }
}

void rp_section_bands(rp_plan *plan)
{
    rp_product *p = rp_plan_add(plan, "bands", "Bands and merge events",
                                "Bands over time (species, axial extent, width), the band count, and the merge "
                                "events found: when, where, which bands merged and which vanished.");
    if (!p) return;
    product_args(p, "bands", plan->rundir, NULL);
    if (!plan->id->nprofiles) p->not_run = no_samples(plan);
}

/* Merge events that bands reported: the data rows of its *events.csv if it
 * wrote one, else a "N merge event(s)" in its stdout. */
static int bands_events(const rp_product *b, const char *dir)
{
    if (!rp_product_ok(b)) return 0;
    for (int i = 0; i < b->nfiles; i++) {
        size_t len = strlen(b->files[i]);
        if (len < 10 || strcmp(b->files[i] + len - 10, "events.csv")) continue;
        char path[5300];
        snprintf(path, sizeof path, "%s/%s", dir, b->files[i]);
        FILE *f = fopen(path, "r");
        if (!f) return 0;
        char line[4096];
        int rows = 0, header = 0;
        while (fgets(line, sizeof line, f)) {
            if (line[0] == '#' || line[0] == '\n') continue;
            if (!header) { header = 1; continue; }
            rows++;
        }
        fclose(f);
        return rows;
    }
    for (const char *s = b->out; s && (s = strstr(s, " merge event")) != NULL; s++) {
        const char *d = s;
        while (d > b->out && d[-1] >= '0' && d[-1] <= '9') d--;
        if (d < s) return atoi(d);
    }
    return 0;
}

/* After bands has run: its first merge event tracked, if it found one. */
void rp_section_merge(rp_plan *plan)
{
    const rp_product *bands = NULL;
    for (int i = 0; i < plan->n; i++)
        if (!strcmp(plan->list[i].name, "bands")) bands = &plan->list[i];
    int ok = bands && rp_product_ok(bands), events = ok ? bands_events(bands, plan->dir) : 0;
    plan->merge_events = ok ? events : -1;
    rp_product *p = rp_plan_add(plan, "merge", "Tracking the particles of a band merge (Fig. 11)",
                                "The particles of the merging and vanishing bands before the first merge event "
                                "(for m the inner halves of its bands), located after it: per species the "
                                "fractions that ended in the merged band, in each neighbouring band, and "
                                "elsewhere.");
    if (!p) return;
    product_args(p, "merge", plan->rundir, (const char *const[]){"--event", "1", NULL});
    if (!ok) {
        p->not_run = "not run: bands did not succeed";
    } else if (events == 0) {
        p->not_run = "not run: bands reported no merge event";
        p->skipped = 1;
    }
}

void rp_section_health(rp_plan *plan)
{
    rp_product *p = rp_plan_add(plan, "health", "Run health: energy residual, overlap, contacts",
                                "The run's own per-revolution record: energy residual (of N m g D), largest "
                                "overlap (of d) and pair and wall contact counts against revolutions; dashed: "
                                "the verdict's limits.");
    if (!p) return;
    product_args(p, "health", plan->rundir, NULL);
    if (plan->id->rev_reached < 0) p->not_run = "not run: the run has recorded no revolution yet";
    else if (!plan->id->has_health) {
        /* not a failure: the file was written by a code that records no such series */
        p->not_run = "not run: the file has no energy residual or overlap series "
                     "(observables/energy_residual, observables/max_overlap: tumbler writes them; "
                     "another code's H5MD file may not)";
        p->skipped = 1;
    }
}
