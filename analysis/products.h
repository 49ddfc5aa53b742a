/* The products of tumbler-analyze, one row each (products.c): its command
 * name, its line in `tumbler-analyze --help`, its own --help, the function
 * that runs it, and its section of the report. The command line (main.c:
 * dispatch and help) and the report (report.c, report_plan.c) both walk
 * this table; a new product is one row here plus its file. */
#ifndef AN_PRODUCTS_H
#define AN_PRODUCTS_H

#include <stdio.h>

typedef struct rp_plan rp_plan;   /* the report's plan (report_plan.h) */

/* Where a product is in the report. */
typedef struct {
    int place;                    /* its sections' place on the page, 1 first; 0: not in the report */
    int after;                    /* 1: planned once the earlier sections have run (it reads what they found) */
    void (*plan)(rp_plan *plan);  /* adds its section(s) and their command lines (report_plan.c) */
} an_report_section;

typedef struct {
    const char *name;             /* tumbler-analyze NAME ... */
    const char *synopsis;         /* its arguments in the main usage ("INPUT --at REV") */
    const char *summary;          /* what it makes, in the main usage; lines separated by \n */
    const char *usage;            /* NAME --help; NULL: the entry prints its own (bands, merge, report) */
    int (*run)(int argc, char **argv);   /* the entry: argv after NAME; returns the exit status */
    an_report_section report;
} an_product;

/* The rows, in the main usage's order; AN_P_* index them. */
enum { AN_P_SPACETIME, AN_P_PROFILES, AN_P_RADIAL, AN_P_RENDER, AN_P_BANDS, AN_P_MERGE, AN_P_SURFACE, AN_P_HEALTH, AN_P_REPORT,
       AN_NPRODUCTS };
extern const an_product an_products[AN_NPRODUCTS];

/* The row named name, NULL if none. */
const an_product *an_product_find(const char *name);
/* The commands' lines of the main usage: "  NAME SYNOPSIS" then the summary
 * at column 37 (on the next line if the first is longer). */
void an_products_usage(FILE *f);

#endif
