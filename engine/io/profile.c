#include "profile.h"

#include <math.h>

#include "slab_volume.h"

double tb_sphere_slab_volume(double r, double zc, double z0, double z1)
{
    return tb_slab_volume(r, z0 - zc, z1 - zc);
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
        tb_slab_add_sphere(0.5 * s->diameter[p], s->pos[p].z, nslices, width,
                           vol + (int64_t)s->species[p] * nslices);
    }
}
