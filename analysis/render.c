/* Shaded, depth-correct sphere images (render.h): each sphere is rasterised
 * pixel by pixel into a z-buffer, so a nearer surface hides a farther one
 * wherever they overlap, whatever the drawing order; PNG through libpng
 * (already on the machine with PLplot's font stack, and it keeps every pixel
 * exactly as computed, which the tests decode). */
#include "render.h"

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int an_image_init(an_image *im, int width, int height)
{
    memset(im, 0, sizeof *im);
    if (width < 1 || height < 1 || (long long)width * height > 100000000LL) {
        fprintf(stderr, "tumbler-analyze: image size %d x %d out of range\n", width, height);
        return AN_BAD_INPUT;
    }
    size_t n = (size_t)width * (size_t)height;
    im->rgb = malloc(3 * n);
    im->depth = malloc(sizeof *im->depth * n);
    im->who = malloc(sizeof *im->who * n);
    if (!im->rgb || !im->depth || !im->who) {
        an_image_free(im);
        fprintf(stderr, "tumbler-analyze: out of memory for a %d x %d image\n", width, height);
        return AN_IO;
    }
    im->width = width;
    im->height = height;
    for (size_t i = 0; i < n; i++) {
        im->rgb[3 * i] = AN_BG_R;
        im->rgb[3 * i + 1] = AN_BG_G;
        im->rgb[3 * i + 2] = AN_BG_B;
        im->depth[i] = -INFINITY;
        im->who[i] = -1;
    }
    return AN_OK;
}

void an_image_free(an_image *im)
{
    free(im->rgb);
    free(im->depth);
    free(im->who);
    memset(im, 0, sizeof *im);
}

/* libpng reports errors through longjmp; the FILE is closed by the caller. */
static int write_rows(FILE *f, const an_image *im, const char *path)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        png_destroy_write_struct(&png, NULL);
        fprintf(stderr, "tumbler-analyze: %s: cannot set up the PNG writer\n", path);
        return AN_IO;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        fprintf(stderr, "tumbler-analyze: %s: PNG write failed\n", path);
        return AN_IO;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)im->width, (png_uint_32)im->height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < im->height; y++)
        png_write_row(png, im->rgb + (size_t)3 * (size_t)im->width * (size_t)y);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return AN_OK;
}

int an_image_write_png(const an_image *im, const char *path)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        return AN_IO;
    }
    int rc = write_rows(f, im, path);
    if (fclose(f) != 0 && rc == AN_OK) {
        perror(path);
        rc = AN_IO;
    }
    return rc;
}

void an_camera_image_size(an_view view, double L, double D, double scale, int margin, int panels,
                          int *width, int *height)
{
    int d = (int)ceil(D * scale);
    if (view == AN_VIEW_AXIAL) {
        *width = panels * (d + 2 * margin);
        *height = d + 2 * margin;
    } else {
        *width = (int)ceil(L * scale) + 2 * margin;
        *height = d + 2 * margin + AN_RULER_HEIGHT;   /* the z ruler below (render_ruler.c) */
    }
}

void an_camera_drum(an_camera *cam, an_view view, double L, double D, double scale, int margin)
{
    cam->view = view;
    cam->scale = scale;
    cam->u0 = 0;
    cam->v0 = -0.5 * D;
    cam->x0 = margin;
    cam->y0 = margin;
    cam->w = (int)ceil(L * scale);
    cam->h = (int)ceil(D * scale);
}

void an_camera_slice(an_camera *cam, double D, double scale, int margin, int panel)
{
    int d = (int)ceil(D * scale);
    cam->view = AN_VIEW_AXIAL;
    cam->scale = scale;
    cam->u0 = -0.5 * D;
    cam->v0 = -0.5 * D;
    cam->x0 = panel * (d + 2 * margin) + margin;
    cam->y0 = margin;
    cam->w = d;
    cam->h = d;
}

/* World point -> camera (u, v, w). */
static void to_camera(an_view view, const float *p, double *u, double *v, double *w)
{
    switch (view) {
    case AN_VIEW_TOP: *u = p[2]; *v = p[0]; *w = p[1]; break;
    case AN_VIEW_BOTTOM: *u = p[2]; *v = -p[0]; *w = -p[1]; break;
    default: *u = p[0]; *v = p[1]; *w = p[2]; break;
    }
}

/* Camera (u, v) -> pixel coordinates (continuous; pixel (i, j) covers
 * [i, i+1) x [j, j+1), row 0 at the top of the camera's rectangle). */
static void to_pixel(const an_camera *cam, double u, double v, double *px, double *py)
{
    *px = cam->x0 + (u - cam->u0) * cam->scale;
    *py = cam->y0 + cam->h - (v - cam->v0) * cam->scale;
}

static void plot_outline_pixel(an_image *im, int x, int y)
{
    if (x < 0 || y < 0 || x >= im->width || y >= im->height) return;
    size_t i = (size_t)y * (size_t)im->width + (size_t)x;
    if (im->who[i] >= 0) return;
    im->rgb[3 * i] = 110;
    im->rgb[3 * i + 1] = 110;
    im->rgb[3 * i + 2] = 120;
}

void an_render_outline(an_image *im, const an_camera *cam, double L, double D)
{
    if (cam->view == AN_VIEW_AXIAL) {
        /* the circle of the curved wall, one pixel wide */
        double cx, cy, rad = 0.5 * D * cam->scale;
        to_pixel(cam, 0, 0, &cx, &cy);
        int n = (int)ceil(2 * M_PI * rad * 2) + 8;
        for (int k = 0; k < n; k++) {
            double a = 2 * M_PI * k / n;
            plot_outline_pixel(im, (int)floor(cx + rad * cos(a)), (int)floor(cy + rad * sin(a)));
        }
        return;
    }
    double xa, ya, xb, yb;
    to_pixel(cam, 0, -0.5 * D, &xa, &ya);
    to_pixel(cam, L, 0.5 * D, &xb, &yb);
    int x0 = (int)floor(xa), x1 = (int)floor(xb), y0 = (int)floor(yb), y1 = (int)floor(ya);
    for (int x = x0; x <= x1; x++) {
        plot_outline_pixel(im, x, y0 - 1);
        plot_outline_pixel(im, x, y1 + 1);
    }
    for (int y = y0; y <= y1; y++) {
        plot_outline_pixel(im, x0 - 1, y);
        plot_outline_pixel(im, x1 + 1, y);
    }
}

void an_render_spheres(an_image *im, const an_camera *cam, const float *pos, const double *diam,
                       long long n, const unsigned char *keep, const unsigned char *col)
{
    double ln = sqrt(AN_LIGHT_X * AN_LIGHT_X + AN_LIGHT_Y * AN_LIGHT_Y + AN_LIGHT_Z * AN_LIGHT_Z);
    double lx = AN_LIGHT_X / ln, ly = AN_LIGHT_Y / ln, lz = AN_LIGHT_Z / ln;
    double hn = sqrt(lx * lx + ly * ly + (lz + 1) * (lz + 1));
    double hx = lx / hn, hy = ly / hn, hz = (lz + 1) / hn;
    /* the camera's rectangle clips (panels of slices sit side by side) */
    int cx0 = cam->x0 < 0 ? 0 : cam->x0, cy0 = cam->y0 < 0 ? 0 : cam->y0;
    int cx1 = cam->x0 + cam->w, cy1 = cam->y0 + cam->h;
    if (cx1 > im->width) cx1 = im->width;
    if (cy1 > im->height) cy1 = im->height;
    for (long long p = 0; p < n; p++) {
        if (keep && !keep[p]) continue;
        double u, v, w, px, py;
        to_camera(cam->view, pos + 3 * p, &u, &v, &w);
        to_pixel(cam, u, v, &px, &py);
        double rad = 0.5 * diam[p];
        /* at least the pixel holding the centre, however small the sphere */
        double rp = fmax(rad * cam->scale, 0.5);
        if (!(fabs(px) < 1e7 && fabs(py) < 1e7 && rp < 1e7)) continue;   /* far off the image: no int overflow */
        int i0 = (int)floor(px - rp), i1 = (int)ceil(px + rp), j0 = (int)floor(py - rp), j1 = (int)ceil(py + rp);
        if (i0 < cx0) i0 = cx0;
        if (j0 < cy0) j0 = cy0;
        if (i1 > cx1 - 1) i1 = cx1 - 1;
        if (j1 > cy1 - 1) j1 = cy1 - 1;
        const unsigned char *base = col + 3 * p;
        for (int j = j0; j <= j1; j++) {
            double dy = (j + 0.5 - py) / rp;
            for (int i = i0; i <= i1; i++) {
                double dx = (i + 0.5 - px) / rp, q = dx * dx + dy * dy;
                if (q > 1) continue;
                double nz = sqrt(1 - q);
                float depth = (float)(w + rad * nz);
                size_t k = (size_t)j * (size_t)im->width + (size_t)i;
                if (!(depth > im->depth[k])) continue;
                im->depth[k] = depth;
                im->who[k] = (int)p;
                /* normal in camera coordinates: image rows grow downward */
                double nx = dx, ny = -dy;
                double dif = nx * lx + ny * ly + nz * lz, spc = nx * hx + ny * hy + nz * hz;
                double shade = AN_AMBIENT + AN_DIFFUSE * (dif > 0 ? dif : 0);
                double hi = 255 * AN_SPECULAR * (spc > 0 ? pow(spc, AN_SHININESS) : 0);
                for (int c = 0; c < 3; c++) {
                    double val = base[c] * shade + hi;
                    im->rgb[3 * k + (size_t)c] = (unsigned char)(val >= 255 ? 255 : lround(val));
                }
            }
        }
    }
}

void an_render_species_rgb(const an_run *r, int c, an_colours scheme, unsigned char rgb[3])
{
    /* the paper's Fig. 8: big copper, small gold, medium silver */
    static const struct { const char *name; unsigned char rgb[3]; } metal[] = {
        {"b", {184, 115, 51}}, {"m", {192, 192, 200}}, {"s", {230, 180, 40}},
    };
    /* the paper's Figs. 1, 5: pure red, green, blue */
    static const struct { const char *name; unsigned char rgb[3]; } primary[] = {
        {"b", {255, 0, 0}}, {"m", {0, 255, 0}}, {"s", {0, 0, 255}},
    };
    if (scheme == AN_COLOURS_PAPER || scheme == AN_COLOURS_RGB)
        for (size_t i = 0; i < 3; i++)
            if (!strcmp(r->species[c], scheme == AN_COLOURS_PAPER ? metal[i].name : primary[i].name)) {
                memcpy(rgb, scheme == AN_COLOURS_PAPER ? metal[i].rgb : primary[i].rgb, 3);
                return;
            }
    int v[3];
    an_species_rgb(r, c, v);   /* the plots' palette (palette.h) */
    for (int i = 0; i < 3; i++) rgb[i] = (unsigned char)v[i];
}

void an_render_colours(const an_run *r, an_colours scheme, unsigned char *col)
{
    unsigned char table[AN_MAX_SPECIES][3];
    for (int c = 0; c < r->nspecies; c++) an_render_species_rgb(r, c, scheme, table[c]);
    for (long long p = 0; p < r->nparticles; p++) memcpy(col + 3 * p, table[r->species_of[p]], 3);
}

void an_render_drum_size(const an_run *r, const float *pos, double *L, double *D)
{
    *L = r->box[2];
    *D = r->box[0];
    if (*L > 0 && *D > 0) return;
    double zmax = 0, rmax = 0;
    for (long long p = 0; p < r->nparticles; p++) {
        double rad = 0.5 * r->diameter[p];
        double z = pos[3 * p + 2] + rad, rr = hypot(pos[3 * p], pos[3 * p + 1]) + rad;
        if (z > zmax) zmax = z;
        if (rr > rmax) rmax = rr;
    }
    if (!(*L > 0)) *L = zmax > 0 ? zmax : 1;
    if (!(*D > 0)) *D = rmax > 0 ? 2 * rmax : 1;
}

void an_render_zmarks(an_image *im, const an_camera *cam, double D, const double *z, int n)
{
    if (cam->view == AN_VIEW_AXIAL) return;
    for (int m = 0; m < n; m++) {
        double xa, ya, xb, yb;
        to_pixel(cam, z[m], -0.5 * D, &xa, &ya);
        to_pixel(cam, z[m], 0.5 * D, &xb, &yb);
        if (!(fabs(xa) < 1e7)) continue;
        int x = (int)floor(xa);
        if (x < 0 || x >= im->width) continue;
        for (int y = (int)floor(yb); y <= (int)floor(ya); y++) {
            if (y < 0 || y >= im->height) continue;
            size_t i = (size_t)y * (size_t)im->width + (size_t)x;
            if (im->who[i] >= 0) continue;
            im->rgb[3 * i] = AN_MARK_R;
            im->rgb[3 * i + 1] = AN_MARK_G;
            im->rgb[3 * i + 2] = AN_MARK_B;
        }
    }
}

int an_render_drum_png(const char *png, const an_run *r, const float *pos, an_view view,
                       const unsigned char *keep, const unsigned char *col, const double *zmarks, int nmarks)
{
    double L, D;
    an_render_drum_size(r, pos, &L, &D);
    double scale = an_render_drum_scale(L);
    int w, h, margin = 10;
    an_camera_image_size(view, L, D, scale, margin, 1, &w, &h);
    an_image im;
    int rc = an_image_init(&im, w, h);
    if (rc) return rc;
    an_camera cam;
    an_camera_drum(&cam, view, L, D, scale, margin);
    an_render_spheres(&im, &cam, pos, r->diameter, r->nparticles, keep, col);
    an_render_outline(&im, &cam, L, D);
    an_render_zmarks(&im, &cam, D, zmarks, nmarks);
    an_render_zruler(&im, &cam, L);
    rc = an_image_write_png(&im, png);
    an_image_free(&im);
    return rc;
}

double an_render_drum_scale(double L)
{
    /* 1200 pixels along the drum, within 6..60 pixels per d (a sphere of
     * d_s stays a shaded disk, not a dot, on a long drum) */
    double s = 1200 / L;
    return s < 6 ? 6 : s > 60 ? 60 : s;
}

double an_render_slice_scale(double D)
{
    double s = 480 / D;
    return s < 2 ? 2 : s > 60 ? 60 : s;
}
