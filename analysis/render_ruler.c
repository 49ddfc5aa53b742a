/* The z ruler under the drum views (top, bottom, species:NAME, and merge's
 * images): tick marks along the axis with their z in d, drawn in a strip of
 * AN_RULER_HEIGHT pixels below the drum by a 5x7 bitmap font of its own
 * (the renders are written with libpng, not a plot library). */
#include "render.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define RULER_R 200
#define RULER_G 200
#define RULER_B 200
#define GLYPH_SCALE 2           /* each font pixel is 2 x 2 image pixels */
#define GLYPH_ADVANCE (6 * GLYPH_SCALE)

/* 5 x 7 glyphs, one byte per row, bit 4 the leftmost column. */
static const struct { char c; unsigned char row[7]; } font[] = {
    {'0', {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}}, {'1', {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}},
    {'2', {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}}, {'3', {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}},
    {'4', {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}}, {'5', {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}},
    {'6', {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}}, {'7', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}}, {'9', {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}},
    {'z', {0x00, 0x00, 0x1f, 0x02, 0x04, 0x08, 0x1f}}, {'d', {0x01, 0x01, 0x0d, 0x13, 0x11, 0x11, 0x0f}},
    {'[', {0x0e, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0e}}, {']', {0x0e, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0e}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c}}, {'-', {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}},
};

static void ruler_pixel(an_image *im, int x, int y)
{
    if (x < 0 || y < 0 || x >= im->width || y >= im->height) return;
    size_t i = (size_t)y * (size_t)im->width + (size_t)x;
    im->rgb[3 * i] = RULER_R;
    im->rgb[3 * i + 1] = RULER_G;
    im->rgb[3 * i + 2] = RULER_B;
}

/* Text with its top-left corner at (x, y); spaces and unknown characters
 * advance only. */
static void text(an_image *im, int x, int y, const char *s)
{
    for (; *s; s++, x += GLYPH_ADVANCE)
        for (size_t g = 0; g < sizeof font / sizeof font[0]; g++) {
            if (font[g].c != *s) continue;
            for (int r = 0; r < 7; r++)
                for (int c = 0; c < 5; c++)
                    if (font[g].row[r] & (0x10 >> c))
                        for (int dy = 0; dy < GLYPH_SCALE; dy++)
                            for (int dx = 0; dx < GLYPH_SCALE; dx++)
                                ruler_pixel(im, x + c * GLYPH_SCALE + dx, y + r * GLYPH_SCALE + dy);
        }
}

static int text_width(const char *s)
{
    return (int)strlen(s) * GLYPH_ADVANCE - GLYPH_SCALE;
}

double an_ruler_step(double scale)
{
    static const double steps[] = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000};
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++)
        if (steps[i] * scale >= AN_RULER_MIN_SPACING) return steps[i];
    return steps[sizeof steps / sizeof steps[0] - 1];
}

void an_render_zruler(an_image *im, const an_camera *cam, double L)
{
    if (cam->view == AN_VIEW_AXIAL) return;
    double step = an_ruler_step(cam->scale), minor = step / (step * cam->scale >= 100 ? 5 : 2);
    int y0 = cam->y0 + cam->h + 2;                /* the ruler's base line, under the drum */
    int x0 = (int)floor(cam->x0 + (0 - cam->u0) * cam->scale);
    int x1 = (int)floor(cam->x0 + (L - cam->u0) * cam->scale);
    for (int x = x0; x <= x1; x++) ruler_pixel(im, x, y0);
    /* minor ticks, then major ones with their labels; the last label ends
     * with the unit */
    for (long k = 0; k * minor <= L + 1e-9; k++) {
        int x = (int)floor(cam->x0 + (k * minor - cam->u0) * cam->scale);
        for (int y = y0; y < y0 + AN_RULER_TICK / 2; y++) ruler_pixel(im, x, y);
    }
    long nmajor = (long)floor(L / step + 1e-9);
    for (long k = 0; k <= nmajor; k++) {
        double z = k * step;
        int x = (int)floor(cam->x0 + (z - cam->u0) * cam->scale);
        for (int y = y0; y < y0 + AN_RULER_TICK; y++) ruler_pixel(im, x, y);
        char lab[32];
        snprintf(lab, sizeof lab, "%.0f", z);
        int w = text_width(lab), lx = x - w / 2;
        if (lx < 0) lx = 0;
        if (lx + w > im->width) lx = im->width - w;
        text(im, lx, y0 + AN_RULER_TICK + 2, lab);
    }
    const char *unit = "z [d]";
    text(im, cam->x0 + cam->w / 2 - text_width(unit) / 2, y0 + AN_RULER_TICK + 2 + 7 * GLYPH_SCALE + 4, unit);
}
