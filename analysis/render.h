/* Sphere images (render.c): the configuration as a person would see it.
 * A software rasteriser with a z-buffer, so depth is right per pixel (also
 * where spheres overlap), written as PNG through libpng. Used by `render`
 * and by `merge` (before/after images of tracked particle sets).
 *
 * Coordinates: the drum's axis is z, gravity along -y, the axis at x = y = 0
 * (docs/output.md). A view maps the world to image axes (u right, v up) and a
 * depth w that grows toward the viewer:
 *   AN_VIEW_TOP     looking along -y: u = z, v = x,  w = y
 *   AN_VIEW_BOTTOM  looking along +y: u = z, v = -x, w = -y
 *   AN_VIEW_AXIAL   looking along -z: u = x, v = y,  w = z
 * so each image is what an eye would see (not a mirror image). */
#ifndef AN_RENDER_H
#define AN_RENDER_H

#include "analyze.h"

typedef enum { AN_VIEW_TOP, AN_VIEW_BOTTOM, AN_VIEW_AXIAL } an_view;

/* An RGB image with its depth and the particle seen at each pixel. */
typedef struct {
    int width, height;
    unsigned char *rgb;       /* 3 per pixel, row 0 at the top */
    float *depth;             /* w of the nearest surface drawn; -inf: none */
    int *who;                 /* index of the particle seen there; -1: none */
} an_image;

/* A view of the world window [u0, u1] x [v0, v1] onto the pixel rectangle
 * (x0, y0, w, h) of an image; the same scale on both axes. */
typedef struct {
    an_view view;
    double u0, v0, scale;     /* pixels per d */
    int x0, y0, w, h;
} an_camera;

/* The shading (docs/analysis.md, render): at a surface point of normal n
 * (camera coordinates, z toward the eye), colour = base * (AN_AMBIENT +
 * AN_DIFFUSE * max(0, n.L)) + 255 * AN_SPECULAR * max(0, n.H)^AN_SHININESS,
 * clamped to 255; L the light direction, H = (L + eye) normalised. */
#define AN_AMBIENT 0.30
#define AN_DIFFUSE 0.70
#define AN_SPECULAR 0.35
#define AN_SHININESS 40.0
#define AN_LIGHT_X (-0.40)
#define AN_LIGHT_Y 0.50
#define AN_LIGHT_Z 0.768       /* (x, y, z) has unit length to 1e-3; normalised in use */

/* Background and drum outline colours. */
#define AN_BG_R 24
#define AN_BG_G 24
#define AN_BG_B 28
#define AN_MARK_R 70            /* axial marks (an_render_zmarks) */
#define AN_MARK_G 110
#define AN_MARK_B 160

int an_image_init(an_image *im, int width, int height);
void an_image_free(an_image *im);
/* Writes the image as an 8-bit RGB PNG. AN_OK or AN_IO (message printed). */
int an_image_write_png(const an_image *im, const char *path);

/* Camera for the whole drum seen from above or below (u along the length
 * L, v across the diameter D), or for one axial cross-section of the drum
 * (diameter D) placed in panel `panel` of a row of panels. `scale` pixels
 * per d; `margin` pixels around. The image size these need: */
void an_camera_drum(an_camera *cam, an_view view, double L, double D, double scale, int margin);
void an_camera_slice(an_camera *cam, double D, double scale, int margin, int panel);
void an_camera_image_size(an_view view, double L, double D, double scale, int margin, int panels,
                          int *width, int *height);

/* Draws the drum's outline (the rectangle of its length and diameter, or the
 * circle of a cross-section) behind everything. */
void an_render_outline(an_image *im, const an_camera *cam, double L, double D);

/* Draws particles p = 0..n-1 with keep[p] != 0 (keep NULL: all), each of
 * colour col[3p..3p+2], as shaded spheres, z-buffered. */
void an_render_spheres(an_image *im, const an_camera *cam, const float *pos, const double *diam,
                       long long n, const unsigned char *keep, const unsigned char *col);

/* Per-particle colours from species. AN_COLOURS_PALETTE (the default, and
 * what merge's 1 means): the plots' colour-blind-safe palette (palette.h,
 * an_species_rgb), so a render and a plot show a species alike;
 * AN_COLOURS_PAPER: b copper, m silver, s gold (the paper's Fig. 8);
 * AN_COLOURS_RGB: pure red, green, blue (the paper's Figs. 1, 5). Other
 * species get the palette either way. col: 3 per particle. */
typedef enum { AN_COLOURS_RGB = 0, AN_COLOURS_PALETTE = 1, AN_COLOURS_PAPER = 2 } an_colours;
void an_render_colours(const an_run *r, an_colours scheme, unsigned char *col);
void an_render_species_rgb(const an_run *r, int c, an_colours scheme, unsigned char rgb[3]);

/* Drum length and diameter: box/edges when present, else the particles'
 * extent (the axis at the origin). */
void an_render_drum_size(const an_run *r, const float *pos, double *L, double *D);

/* Pixels per d: 1200 pixels along a drum of length L (within 6..60), and
 * 480 across a cross-section of diameter D. */
double an_render_drum_scale(double L);
double an_render_slice_scale(double D);

/* Marks the axial positions z[0..n-1] (top and bottom views): one-pixel
 * lines across the drum, behind the spheres (band edges in `merge`). */
void an_render_zmarks(an_image *im, const an_camera *cam, double D, const double *z, int n);

/* The z ruler (render_ruler.c) in a strip of AN_RULER_HEIGHT pixels under
 * the drum in the top and bottom views (an_camera_image_size leaves room for
 * it): a base line along the drum, a major tick (AN_RULER_TICK pixels) every
 * an_ruler_step(scale) d labelled with its z, minor ticks between, and
 * "z [d]" centred below, in light grey (200, 200, 200). */
#define AN_RULER_HEIGHT 48
#define AN_RULER_TICK 8
#define AN_RULER_MIN_SPACING 60  /* pixels between labelled ticks at least */
double an_ruler_step(double scale);   /* the smallest of 1, 2, 5, 10, 20, ... d that many pixels apart */
void an_render_zruler(an_image *im, const an_camera *cam, double L);

/* One complete image of the drum seen along `view` (top or bottom) with the
 * kept particles and the marks (n may be 0), written to png: what `merge`
 * uses. */
int an_render_drum_png(const char *png, const an_run *r, const float *pos, an_view view,
                       const unsigned char *keep, const unsigned char *col, const double *zmarks, int nmarks);

#endif
