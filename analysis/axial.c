/* Axial profiles from positions: the solid volume of each species in
 * slices normal to the drum's axis, each sphere cut exactly by the slice
 * planes (MODEL.md, "What the paper measures"). The engine records the same
 * observable (engine/io/profile.c, observables/axial_volume); both use the one
 * definition in engine/io/slab_volume.h, here for files that have frames and
 * no recorded profiles (another code's H5MD). Pure: no I/O. */
#include "axial.h"

#include <math.h>

#include "slab_volume.h"  /* the engine's own arithmetic (engine/io/) */

double an_slab_volume(double rad, double a, double b)
{
    return tb_slab_volume(rad, a, b);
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
        tb_slab_add_sphere(0.5 * diam[p], z[p], nslices, width, vol + (long long)species[p] * nslices);
    }
}
