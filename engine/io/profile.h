/* Axial profiles (MODEL.md "What the paper measures"): the solid volume of
 * each species in slices normal to the drum's axis, each sphere split
 * exactly between the slices it straddles. */
#ifndef TB_PROFILE_H
#define TB_PROFILE_H

#include <stdint.h>

#include "sim.h"

/* The volume of the sphere of radius r centred at z = zc that lies in the
 * slab z0 <= z <= z1 (z0 may be -INFINITY, z1 +INFINITY): pi (b - a)
 * (r^2 - (a^2 + ab + b^2)/3) with a, b the slab's ends relative to zc,
 * clipped to [-r, r]. 0 when they do not meet. */
double tb_sphere_slab_volume(double r, double zc, double z0, double z1);

/* ceil(length / width) slices of the given width from z = 0 (the last one
 * may be narrower); at least 1. */
int64_t tb_profile_nslices(double length, double width);

/* The solid volume per species and slice of s's particles, by their actual
 * diameters, into vol[species * nslices + slice] (nspecies x nslices,
 * overwritten). Slice k covers [k w, (k + 1) w]; the first slice extends to
 * -inf and the last to +inf, so that the part of a sphere pressed into an
 * end plate counts in the end slice and every profile sums to the total
 * particle volume. Serial, in particle order: the same bits for any thread
 * count. */
void tb_profile_axial(const tb_sim *s, int64_t nslices, double width, double *vol);

#endif
