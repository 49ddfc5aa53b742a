/* render: one frame as a person would see it (the paper's Figs. 7, 8, 10):
 * the drum from above or below, one species alone (seen from above, the
 * others transparent), or thin cross-sections seen along the axis. The CSV
 * says, per species, how many particles were drawn and how many are seen
 * (own at least one pixel), and the fraction of the covered pixels each
 * species owns: the surface composition a camera would measure. Views of
 * the whole drum also write OUT-axial.csv, that composition per 1 d of the
 * axis: where the bands are at the surface a camera sees (the paper's
 * remark that the s bands are narrower at the free surface than below it
 * is a comparison of the top and bottom views' columns). */
#include "products.h"
#include "render.h"
#include "compute.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* its --help: the product table's row (products.c) */
static const char *usage(void)
{
    return an_products[AN_P_RENDER].usage;
}

#define MAX_SLICES 16

typedef struct {
    an_view view;
    int only;                 /* species index for species:NAME, else -1 */
    const char *only_name;
    int nslices;
    double z[MAX_SLICES];
    const char *spec;         /* the --view text */
} view_opts;

static int parse_view(const char *s, view_opts *v)
{
    memset(v, 0, sizeof *v);
    v->only = -1;
    v->spec = s;
    if (!strcmp(s, "top")) { v->view = AN_VIEW_TOP; return AN_OK; }
    if (!strcmp(s, "bottom")) { v->view = AN_VIEW_BOTTOM; return AN_OK; }
    if (!strncmp(s, "species:", 8) && s[8]) {
        v->view = AN_VIEW_TOP;
        v->only_name = s + 8;
        return AN_OK;
    }
    if (!strncmp(s, "slices:", 7)) {
        v->view = AN_VIEW_AXIAL;
        const char *p = s + 7;
        for (;;) {                /* Z1,Z2,...: every item a number, no empty ones */
            char *end;
            errno = 0;
            double z = strtod(p, &end);
            if (errno || end == p || !isfinite(z) || (*end && *end != ',')) break;
            if (v->nslices == MAX_SLICES) {
                fprintf(stderr, "tumbler-analyze: --view %s: at most %d slices\n", s, MAX_SLICES);
                return AN_USAGE;
            }
            v->z[v->nslices++] = z;
            if (!*end) return AN_OK;
            p = end + 1;
        }
    }
    fprintf(stderr, "tumbler-analyze: bad --view %s (top, bottom, species:NAME or slices:Z1,Z2,...)\n%s", s, usage());
    return AN_USAGE;
}

static void csv_panel(FILE *f, const an_run *r, const char *panel, double zlo, double zhi,
                      const long long drawn[], const long long seen[], const long long pix[])
{
    long long tot = 0;
    for (int c = 0; c < r->nspecies; c++) tot += pix[c];
    for (int c = 0; c < r->nspecies; c++) {
        fprintf(f, "%s,%.6g,%.6g,%s,%lld,%lld,%lld,", panel, zlo, zhi, r->species[c], drawn[c], seen[c], pix[c]);
        if (tot > 0) fprintf(f, "%.6f", (double)pix[c] / (double)tot);
        fprintf(f, "\n");
    }
}

/* The drum views' composition along the axis: the pixels each species owns
 * per axial slice [k, k + 1) d (a pixel column belongs to the slice of its
 * centre), as shares of the slice's covered pixels. */
/* Compute the composition along the axis, and write it (draw). */
static int write_axial(const char *path, const an_run *r, const an_image *im, const an_camera *cam,
                       double L, const char *vspec, double rev, long long step)
{
    int nz = (int)ceil(L);
    if (nz < 1) nz = 1;
    long long *pix = malloc(sizeof *pix * (size_t)nz * AN_MAX_SPECIES);
    if (!pix) { fprintf(stderr, "tumbler-analyze: out of memory\n"); return AN_IO; }
    an_axial_pixels(im, cam, r->species_of, nz, pix);
    FILE *f = fopen(path, "w");
    if (!f) { perror(path); free(pix); return AN_IO; }
    fprintf(f, "# tumbler-analyze render: %s\n", r->path);
    fprintf(f, "# view %s, frame at %s %.6g (step %lld); per 1 d slice of the axis: phi_X = pixels of X / "
               "covered pixels (the composition the camera sees), pixels = covered pixels\n",
            vspec, an_run_rev_unit(r), rev, step);
    fprintf(f, "z_lo [d],z_hi [d],z_mid [d]");
    for (int c = 0; c < r->nspecies; c++) fprintf(f, ",phi_%s [1]", r->species[c]);
    fprintf(f, ",pixels [1]\n");
    for (int k = 0; k < nz; k++) {
        double zhi = k + 1 < L ? k + 1 : L;
        long long tot = 0;
        for (int c = 0; c < r->nspecies; c++) tot += pix[(size_t)k * AN_MAX_SPECIES + (size_t)c];
        fprintf(f, "%d,%.6g,%.6g", k, zhi, 0.5 * (k + zhi));
        for (int c = 0; c < r->nspecies; c++)
            fprintf(f, ",%.6f", tot ? (double)pix[(size_t)k * AN_MAX_SPECIES + (size_t)c] / (double)tot : 0.0);
        fprintf(f, ",%lld\n", tot);
    }
    free(pix);
    if (fclose(f) != 0) { perror(path); return AN_IO; }
    return AN_OK;
}

/* Removes --view and --colours from argv (the shared parser takes the rest). */
static int take_own(int argc, char **argv, char **rest, int *nrest, const char **view, an_colours *paper)
{
    *nrest = 0;
    *view = NULL;
    *paper = AN_COLOURS_PALETTE;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--view") || !strcmp(argv[i], "--colours") || !strcmp(argv[i], "--colors")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "tumbler-analyze: %s needs a value\n%s", argv[i], usage());
                return AN_USAGE;
            }
            if (!strcmp(argv[i], "--view")) *view = argv[i + 1];
            else if (!strcmp(argv[i + 1], "palette")) *paper = AN_COLOURS_PALETTE;
            else if (!strcmp(argv[i + 1], "paper")) *paper = AN_COLOURS_PAPER;
            else if (!strcmp(argv[i + 1], "rgb")) *paper = AN_COLOURS_RGB;
            else {
                fprintf(stderr, "tumbler-analyze: bad value for %s: %s (palette, paper or rgb)\n%s", argv[i], argv[i + 1], usage());
                return AN_USAGE;
            }
            i++;
        } else {
            rest[(*nrest)++] = argv[i];
        }
    }
    return AN_OK;
}

/* The command line: the shared options, --view and --colours. */
static int parse_args(int argc, char **argv, an_opts *o, view_opts *v, an_colours *paper)
{
    char **rest = malloc(sizeof *rest * (size_t)(argc + 1));
    if (!rest) return AN_IO;
    int nrest, rc;
    const char *vspec;
    if ((rc = take_own(argc, argv, rest, &nrest, &vspec, paper)) ||
        (rc = an_parse(nrest, rest, AN_OPT_AT, usage(), "render", o))) {
        free(rest);
        return rc;
    }
    free(rest);
    if (!vspec) {
        fprintf(stderr, "tumbler-analyze: --view is required\n%s", usage());
        return AN_USAGE;
    }
    return parse_view(vspec, v);
}

/* Read: the frame at or before --at (t), and species:NAME's index. */
static int read_frame(const an_run *r, const an_opts *o, view_opts *v, long long *t, float *pos)
{
    if (v->only_name) {
        for (int c = 0; c < r->nspecies; c++)
            if (!strcmp(r->species[c], v->only_name)) v->only = c;
        if (v->only < 0) {
            fprintf(stderr, "tumbler-analyze: %s: --view %s: no species %s in particles/all/species (it has",
                    r->path, v->spec, v->only_name);
            for (int c = 0; c < r->nspecies; c++) fprintf(stderr, " %s", r->species[c]);
            fprintf(stderr, ")\n");
            return AN_BAD_INPUT;
        }
    }
    if (an_select(r, r->frame_time, r->nframes, o->at, 1, t, "frame") < 0) return AN_BAD_INPUT;
    int got = an_run_frame(r, *t, pos);
    if (got == AN_BAD_INPUT) return got;
    if (got == 1) {
        fprintf(stderr, "tumbler-analyze: %s: the frame at step %lld is missing (its segment file is gone)\n",
                r->path, r->frame_step[*t]);
        return AN_BAD_INPUT;
    }
    return AN_OK;
}

/* What was drawn and seen, summed over the panels. */
typedef struct {
    long long ndrawn, nseen;
    int w, h;
} render_totals;

/* Draw and compute: the cross-sections side by side, their counts. */
static int draw_slices(an_image *im, FILE *f, const an_run *r, const view_opts *v, const float *pos,
                       unsigned char *keep, const unsigned char *col, double L, double D, render_totals *tot)
{
    double dmax = 0;
    for (long long p = 0; p < r->nparticles; p++) dmax = fmax(dmax, r->diameter[p]);
    int margin = 10, rc;
    double scale = an_render_slice_scale(D);
    an_camera_image_size(v->view, L, D, scale, margin, v->nslices, &tot->w, &tot->h);
    if ((rc = an_image_init(im, tot->w, tot->h))) return rc;
    for (int s = 0; s < v->nslices; s++) {
        double zlo = v->z[s] - 0.5 * dmax, zhi = v->z[s] + 0.5 * dmax;
        an_keep_slab(pos, r->nparticles, zlo, zhi, keep);
        an_camera cam;
        an_camera_slice(&cam, D, scale, margin, s);
        an_render_spheres(im, &cam, pos, r->diameter, r->nparticles, keep, col);
        an_render_outline(im, &cam, L, D);
        long long drawn[AN_MAX_SPECIES], seen[AN_MAX_SPECIES], pix[AN_MAX_SPECIES];
        an_visible_counts(im, &cam, r->species_of, r->nparticles, keep, drawn, seen, pix);
        char panel[64];
        snprintf(panel, sizeof panel, "z=%g", v->z[s]);
        csv_panel(f, r, panel, zlo, zhi, drawn, seen, pix);
        for (int c = 0; c < r->nspecies; c++) { tot->ndrawn += drawn[c]; tot->nseen += seen[c]; }
    }
    return AN_OK;
}

/* Draw and compute: the drum from above or below, its counts and its
 * composition along the axis (OUT-axial.csv). */
static int draw_drum(an_image *im, FILE *f, const char *axial, const an_run *r, const view_opts *v,
                     const float *pos, unsigned char *keep, const unsigned char *col, double L, double D, double rev,
                     long long step, render_totals *tot)
{
    int margin = 10, rc;
    double scale = an_render_drum_scale(L);
    an_camera_image_size(v->view, L, D, scale, margin, 1, &tot->w, &tot->h);
    if ((rc = an_image_init(im, tot->w, tot->h))) return rc;
    an_keep_species(r->species_of, r->nparticles, v->only, keep);
    an_camera cam;
    an_camera_drum(&cam, v->view, L, D, scale, margin);
    an_render_spheres(im, &cam, pos, r->diameter, r->nparticles, keep, col);
    an_render_outline(im, &cam, L, D);
    an_render_zruler(im, &cam, L);
    long long drawn[AN_MAX_SPECIES], seen[AN_MAX_SPECIES], pix[AN_MAX_SPECIES];
    an_visible_counts(im, &cam, r->species_of, r->nparticles, keep, drawn, seen, pix);
    csv_panel(f, r, v->view == AN_VIEW_BOTTOM ? "bottom" : v->only < 0 ? "top" : v->spec, 0, L, drawn, seen, pix);
    for (int c = 0; c < r->nspecies; c++) { tot->ndrawn += drawn[c]; tot->nseen += seen[c]; }
    return write_axial(axial, r, im, &cam, L, v->spec, rev, step);
}

int an_render_main(int argc, char **argv)
{
    an_opts o;
    view_opts v;
    an_colours paper;
    int rc = parse_args(argc, argv, &o, &v, &paper);
    if (rc) return rc < 0 ? AN_OK : rc;
    char png[4200], csv[4200], axial[4200];
    if ((rc = an_out_paths(o.out, png, csv, sizeof png))) return rc;
    if ((size_t)snprintf(axial, sizeof axial, "%s-axial.csv", o.out) >= sizeof axial) {
        fprintf(stderr, "tumbler-analyze: output name too long: %s\n", o.out);
        return AN_USAGE;
    }

    an_run r;
    if ((rc = an_run_open(&r, o.input))) return rc;
    float *pos = NULL;
    unsigned char *col = NULL, *keep = NULL;
    an_image im = {0};
    FILE *f = NULL;
    long long t = 0;
    if ((rc = an_run_need_frames(&r, "render"))) goto out;
    long long N = r.nparticles;
    pos = malloc(sizeof *pos * 3 * (size_t)N);
    col = malloc(3 * (size_t)N);
    keep = malloc((size_t)N);
    if (!pos || !col || !keep) { fprintf(stderr, "tumbler-analyze: out of memory\n"); rc = AN_IO; goto out; }
    if ((rc = read_frame(&r, &o, &v, &t, pos))) goto out;
    double L, D, rev = an_run_rev(&r, r.frame_time[t]);
    an_render_drum_size(&r, pos, &L, &D);
    an_render_colours(&r, paper, col);
    for (int s = 0; s < v.nslices; s++)
        if (!(v.z[s] >= 0 && v.z[s] <= L)) {
            fprintf(stderr, "tumbler-analyze: %s: --view %s: z = %g is outside the drum (0..%g)\n",
                    r.path, v.spec, v.z[s], L);
            rc = AN_BAD_INPUT;
            goto out;
        }

    if (!(f = fopen(csv, "w"))) { perror(csv); rc = AN_IO; goto out; }
    fprintf(f, "# tumbler-analyze render: %s\n", r.path);
    fprintf(f, "# view %s, frame at %s %.6g (step %lld), colours %s; drawn: particles in the view, "
               "visible: own at least one pixel, pixel_fraction: share of the covered pixels\n",
            v.spec, an_run_rev_unit(&r), rev, r.frame_step[t], paper == AN_COLOURS_PALETTE ? "palette" : paper == AN_COLOURS_PAPER ? "paper" : "rgb");
    fprintf(f, "panel,z_lo [d],z_hi [d],species,drawn [1],visible [1],pixels [1],pixel_fraction [1]\n");
    render_totals tot = {0};
    rc = v.view == AN_VIEW_AXIAL ? draw_slices(&im, f, &r, &v, pos, keep, col, L, D, &tot)
                                 : draw_drum(&im, f, axial, &r, &v, pos, keep, col, L, D, rev, r.frame_step[t], &tot);
    if (rc) goto out;
    if (fclose(f) != 0) { f = NULL; perror(csv); rc = AN_IO; goto out; }
    f = NULL;
    if ((rc = an_image_write_png(&im, png))) goto out;
    printf("render: view %s of the frame at %s %g (step %lld): %lld particles drawn, %lld visible, %d x %d pixels\n",
           v.spec, an_run_rev_unit(&r), rev, r.frame_step[t], tot.ndrawn, tot.nseen, tot.w, tot.h);
    printf("wrote %s\nwrote %s\n", png, csv);
    if (v.view != AN_VIEW_AXIAL) printf("wrote %s\n", axial);

out:
    if (f) fclose(f);
    an_image_free(&im);
    free(pos);
    free(col);
    free(keep);
    an_run_close(&r);
    return rc;
}
