/* Axial profiles from positions (axial.c): the engine's observable
 * observables/axial_volume (engine/io/profile.c) computed by the analysis, for
 * files with frames and no recorded profiles. Pure functions, no I/O. */
#ifndef AN_AXIAL_H
#define AN_AXIAL_H

/* At most this many slices (the engine's [output] limit). */
#define AN_AXIAL_MAX_SLICES 1000000

/* Exact volume of the part of a sphere of radius rad, centre at 0, between
 * the planes a < b (clipped to [-rad, rad]); 0 if b <= a. */
double an_slab_volume(double rad, double a, double b);

/* Slices of width `width` over a drum of length `length`, as the engine
 * counts them: ceil(length / width), at least 1; -1 if more than
 * AN_AXIAL_MAX_SLICES. */
int an_axial_nslices(double length, double width);

/* Slice k's axial extent within [0, length]: [k w, (k + 1) w), the last one
 * to length. */
void an_axial_slice(double length, double width, int nslices, int k, double *lo, double *hi);

/* vol[c * nslices + k] := the solid volume of species c in slice k of the n
 * spheres (axial centre z[p], diameter diam[p], species species[p] in
 * 0..nspecies-1); slice k spans [k w, (k + 1) w), the first from -inf and
 * the last to +inf (a sphere pressed into an end plate counts whole). */
void an_axial_volumes(const double *z, const double *diam, const int *species, long long n, int nspecies,
                      int nslices, double width, double *vol);

#endif
