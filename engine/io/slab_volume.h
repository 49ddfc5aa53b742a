/* The arithmetic of the axial-profile observable (MODEL.md, "What the
 * paper measures"): the volume of a sphere cut by slice planes normal to
 * the axis. Written once, header-only and free of the engine's state, so
 * that the engine's recorded profiles (profile.c) and the analysis'
 * profiles computed from another code's frames (analysis/axial.c) are the
 * same numbers bit for bit. */
#ifndef TB_SLAB_VOLUME_H
#define TB_SLAB_VOLUME_H

#include <math.h>
#include <stdint.h>

/* The volume of a sphere of radius r between the planes at a and b
 * measured from its centre (a may be -INFINITY, b +INFINITY), clipped to
 * [-r, r]; 0 when they do not meet. */
static inline double tb_slab_volume(double r, double a, double b)
{
    if (a < -r) a = -r;
    if (b > r) b = r;
    if (!(a < b)) return 0.0;
    /* pi * integral_a^b (r^2 - t^2) dt, with b^3 - a^3 = (b - a)(a^2 + ab + b^2) */
    return M_PI * (b - a) * (r * r - (a * a + a * b + b * b) / 3.0);
}

/* Adds the sphere (radius r, centre zc) to row[0..nslices-1], slice k
 * covering [k width, (k + 1) width]; the first slice reaches to -inf and
 * the last to +inf, so that a sphere pressed into an end plate counts whole. */
static inline void tb_slab_add_sphere(double r, double zc, int64_t nslices, double width, double *row)
{
    /* the slices that [zc - r, zc + r] can touch, one more on each side so
     * that the rounding of the division loses no sliver */
    double lo = floor((zc - r) / width) - 1.0, hi = floor((zc + r) / width) + 1.0;
    double top = (double)(nslices - 1);
    int64_t k0 = !(lo > 0.0) ? 0 : lo >= top ? nslices - 1 : (int64_t)lo;  /* NaN: 0 */
    int64_t k1 = !(hi > 0.0) ? 0 : hi >= top ? nslices - 1 : (int64_t)hi;
    for (int64_t k = k0; k <= k1; k++) {
        double z0 = k == 0 ? -INFINITY : (double)k * width;
        double z1 = k == nslices - 1 ? INFINITY : (double)(k + 1) * width;
        row[k] += tb_slab_volume(r, z0 - zc, z1 - zc);
    }
}

#endif
