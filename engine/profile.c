#include "profile.h"

#include <math.h>

double tb_sphere_slab_volume(double r, double zc, double z0, double z1)
{
    double a = z0 - zc, b = z1 - zc;
    if (a < -r) a = -r;
    if (b > r) b = r;
    if (!(a < b)) return 0.0;
    /* pi * integral_a^b (r^2 - t^2) dt, with b^3 - a^3 = (b - a)(a^2 + ab + b^2) */
    return M_PI * (b - a) * (r * r - (a * a + a * b + b * b) / 3.0);
}

int64_t tb_profile_nslices(double length, double width)
{
    double q = ceil(length / width);
    int64_t n = q >= 1.0 ? (int64_t)q : 1;
    /* length / width may round up past an exact multiple */
    if (n > 1 && (double)(n - 1) * width >= length) n--;
    return n;
}

void tb_profile_axial(const tb_sim *s, int64_t nslices, double width, double *vol)
{
    int64_t nk = (int64_t)s->scene.nspecies * nslices;
    for (int64_t k = 0; k < nk; k++) vol[k] = 0.0;
    for (int64_t p = 0; p < s->n; p++) {
        double r = 0.5 * s->diameter[p], zc = s->pos[p].z;
        double *row = vol + (int64_t)s->species[p] * nslices;
        /* the slices that [zc - r, zc + r] can touch, one more on each side
         * so that the rounding of the division loses no sliver */
        double lo = floor((zc - r) / width) - 1.0, hi = floor((zc + r) / width) + 1.0;
        double top = (double)(nslices - 1);
        int64_t k0 = !(lo > 0.0) ? 0 : lo >= top ? nslices - 1 : (int64_t)lo;  /* NaN: 0 */
        int64_t k1 = !(hi > 0.0) ? 0 : hi >= top ? nslices - 1 : (int64_t)hi;
        for (int64_t k = k0; k <= k1; k++) {
            double z0 = k == 0 ? -INFINITY : (double)k * width;
            double z1 = k == nslices - 1 ? INFINITY : (double)(k + 1) * width;
            row[k] += tb_sphere_slab_volume(r, zc, z0, z1);
        }
    }
}
