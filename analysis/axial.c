/* Axial profiles from positions: the solid volume of each species in
 * slices normal to the drum's axis, each sphere cut exactly by the slice
 * planes (MODEL.md, "What the paper measures"). The engine records the same
 * observable (engine/profile.c, observables/axial_volume); this is the
 * analysis' own copy of that definition, for files that have frames and no
 * recorded profiles (another code's H5MD). Pure: no I/O. */
#include "axial.h"

#include <math.h>

double an_slab_volume(double rad, double a, double b)
{
    if (a < -rad) a = -rad;
    if (b > rad) b = rad;
    if (!(a < b)) return 0;
    /* pi * integral_a^b (rad^2 - t^2) dt, with b^3 - a^3 = (b - a)(a^2 + ab + b^2) */
    return M_PI * (b - a) * (rad * rad - (a * a + a * b + b * b) / 3);
}

int an_axial_nslices(double length, double width)
{
    double q = ceil(length / width);
    if (!(q >= 1)) return 1;
    if (q > AN_AXIAL_MAX_SLICES) return -1;
    int n = (int)q;
    /* length / width may round up past an exact multiple */
    if (n > 1 && (double)(n - 1) * width >= length) n--;
    return n;
}

void an_axial_slice(double length, double width, int nslices, int k, double *lo, double *hi)
{
    *lo = k * width;
    *hi = k == nslices - 1 ? length : (k + 1) * width;
    if (*hi > length) *hi = length;
}

void an_axial_volumes(const double *z, const double *diam, const int *species, long long n, int nspecies,
                      int nslices, double width, double *vol)
{
    for (long long i = 0; i < (long long)nspecies * nslices; i++) vol[i] = 0;
    for (long long p = 0; p < n; p++) {
        double r = 0.5 * diam[p], zc = z[p];
        double *row = vol + (long long)species[p] * nslices;
        /* the slices [zc - r, zc + r] can touch, one more on each side so
         * that the rounding of the division loses no sliver */
        double lo = floor((zc - r) / width) - 1, hi = floor((zc + r) / width) + 1, top = nslices - 1;
        int k0 = !(lo > 0) ? 0 : lo >= top ? nslices - 1 : (int)lo;
        int k1 = !(hi > 0) ? 0 : hi >= top ? nslices - 1 : (int)hi;
        for (int k = k0; k <= k1; k++) {
            /* the end slices reach past the plates: a pressed-in sphere counts whole */
            double z0 = k == 0 ? -INFINITY : k * width, z1 = k == nslices - 1 ? INFINITY : (k + 1) * width;
            row[k] += an_slab_volume(r, z0 - zc, z1 - zc);
        }
    }
}
