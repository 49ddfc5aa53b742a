/* The report's plan (report_plan.c): the sections of the page and the
 * command line of each, made by the products' rows (products.h) in their
 * places; report.c runs them. */
#ifndef AN_REPORT_PLAN_H
#define AN_REPORT_PLAN_H

#include "products.h"
#include "report.h"

struct rp_plan {
    rp_product *list;             /* the sections so far */
    int n, max;
    const rp_identity *id;
    const char *rundir;           /* absolute */
    const char *dir;              /* the report's folder */
    const char *last, *lastp;     /* LAST (newest frame) for the frame products and the profiles ("": none) */
    int merge_events;             /* what bands found; -1: unknown */
};

/* Adds the sections of the rows with report.after == after, in the order
 * of their report.place. */
void rp_plan_sections(rp_plan *plan, int after);

/* A new section NAME (its output prefix), NULL if the page is full. */
rp_product *rp_plan_add(rp_plan *plan, const char *name, const char *title, const char *caption);

/* Each row's report section (report_plan.c). */
void rp_section_spacetime(rp_plan *plan);
void rp_section_profiles(rp_plan *plan);
void rp_section_radial(rp_plan *plan);
void rp_section_surface(rp_plan *plan);
void rp_section_render(rp_plan *plan);
void rp_section_bands(rp_plan *plan);
void rp_section_merge(rp_plan *plan);
void rp_section_health(rp_plan *plan);

#endif
