/* Compute steps of render (compute.h): which particles a view draws, and
 * what the rendered image shows of each species. No I/O. */
#include "compute.h"

#include <math.h>
#include <stdlib.h>

void an_keep_slab(const float *pos, long long n, double zlo, double zhi, unsigned char *keep)
{
    for (long long p = 0; p < n; p++) keep[p] = pos[3 * p + 2] >= zlo && pos[3 * p + 2] < zhi;
}

void an_keep_species(const int *species, long long n, int only, unsigned char *keep)
{
    for (long long p = 0; p < n; p++) keep[p] = only < 0 || species[p] == only;
}

void an_visible_counts(const an_image *im, const an_camera *cam, const int *species, long long n,
                       const unsigned char *keep, long long drawn[], long long seen[], long long pix[])
{
    unsigned char *hit = calloc((size_t)(n ? n : 1), 1);
    for (int c = 0; c < AN_MAX_SPECIES; c++) drawn[c] = seen[c] = pix[c] = 0;
    for (long long p = 0; p < n; p++)
        if (!keep || keep[p]) drawn[species[p]]++;
    for (int j = cam->y0; j < cam->y0 + cam->h && j < im->height; j++)
        for (int i = cam->x0; i < cam->x0 + cam->w && i < im->width; i++) {
            int p = im->who[(size_t)j * (size_t)im->width + (size_t)i];
            if (p < 0) continue;
            pix[species[p]]++;
            if (hit && !hit[p]) {
                hit[p] = 1;
                seen[species[p]]++;
            }
        }
    free(hit);
}

void an_axial_pixels(const an_image *im, const an_camera *cam, const int *species, int nz, long long *pix)
{
    for (long long i = 0; i < (long long)nz * AN_MAX_SPECIES; i++) pix[i] = 0;
    for (int i = cam->x0; i < cam->x0 + cam->w && i < im->width; i++) {
        double z = cam->u0 + (i + 0.5 - cam->x0) / cam->scale;
        int k = (int)floor(z);
        if (k < 0 || k >= nz) continue;
        for (int j = cam->y0; j < cam->y0 + cam->h && j < im->height; j++) {
            int p = im->who[(size_t)j * (size_t)im->width + (size_t)i];
            if (p >= 0) pix[(size_t)k * AN_MAX_SPECIES + (size_t)species[p]]++;
        }
    }
}
