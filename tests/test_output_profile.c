/* Axial profiles (engine/io/profile.c): the exact volume of a sphere cut by a
 * slab, for a sphere inside one slice, straddling two and three, and at
 * random, always summing to 4/3 pi r^3; the slice count; and the profile of
 * particles placed by hand, including spheres pressed into the end plates,
 * against volumes worked out by hand, with volume fractions summing to one. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "profile.h"
#include "scene_fixture.h"

static double sphere(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

/* a cap of height h of a sphere of radius r */
static double cap(double r, double h) { return M_PI * h * h * (3.0 * r - h) / 3.0; }

static void test_slab(void)
{
    double r = 0.5;
    /* inside one slice, and outside it */
    CHECK_REL(tb_sphere_slab_volume(r, 2.5, 2.0, 3.0), sphere(r), 1e-15);
    CHECK(tb_sphere_slab_volume(r, 2.5, 0.0, 2.0) == 0.0, "touching slab not empty");
    CHECK(tb_sphere_slab_volume(r, 2.5, 3.0, 4.0) == 0.0, "touching slab not empty");
    CHECK(tb_sphere_slab_volume(r, 2.5, 5.0, 6.0) == 0.0, "far slab not empty");
    CHECK(tb_sphere_slab_volume(r, 2.5, 3.0, 2.0) == 0.0, "reversed slab not empty");
    CHECK_REL(tb_sphere_slab_volume(r, 2.5, -INFINITY, INFINITY), sphere(r), 1e-15);

    /* straddling two: halves, then an off-centre cut */
    CHECK_REL(tb_sphere_slab_volume(r, 2.0, 1.0, 2.0), sphere(r) / 2, 1e-15);
    CHECK_REL(tb_sphere_slab_volume(r, 2.0, 2.0, 3.0), sphere(r) / 2, 1e-15);
    double lo = tb_sphere_slab_volume(r, 2.2, 1.0, 2.0), hi = tb_sphere_slab_volume(r, 2.2, 2.0, 3.0);
    CHECK_REL(lo, cap(r, 0.3), 1e-14);
    CHECK_REL(hi, sphere(r) - cap(r, 0.3), 1e-14);
    CHECK_REL(lo + hi, sphere(r), 1e-12);

    /* straddling three: two caps of height 0.3 and the middle */
    r = 0.8;
    double v1 = tb_sphere_slab_volume(r, 2.5, 1.0, 2.0);
    double v2 = tb_sphere_slab_volume(r, 2.5, 2.0, 3.0);
    double v3 = tb_sphere_slab_volume(r, 2.5, 3.0, 4.0);
    CHECK_REL(v1, cap(r, 0.3), 1e-14);
    CHECK_REL(v3, cap(r, 0.3), 1e-14);
    CHECK_REL(v2, sphere(r) - 2 * cap(r, 0.3), 1e-14);
    CHECK_REL(v1 + v2 + v3, sphere(r), 1e-12);

    /* at random: sums over the slices of any width are the sphere */
    uint64_t x = 12345;
    double worst = 0.0;
    for (int t = 0; t < 2000; t++) {
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        double u1 = (double)(x >> 11) * 0x1.0p-53;
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        double u2 = (double)(x >> 11) * 0x1.0p-53;
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        double u3 = (double)(x >> 11) * 0x1.0p-53;
        double rr = 0.05 + 2.0 * u1, zc = 10.0 * u2, w = 0.01 + 1.5 * u3;
        double sum = 0.0;
        for (int k = (int)floor((zc - rr) / w) - 2; k <= (int)floor((zc + rr) / w) + 2; k++)
            sum += tb_sphere_slab_volume(rr, zc, k * w, (k + 1) * w);
        double rel = fabs(sum - sphere(rr)) / sphere(rr);
        if (rel > worst) worst = rel;
    }
    CHECK(worst <= 1e-12, "random spheres: worst relative error %g", worst);
}

static void test_nslices(void)
{
    CHECK(tb_profile_nslices(24.0, 1.0) == 24, "24 / 1: %lld", (long long)tb_profile_nslices(24.0, 1.0));
    CHECK(tb_profile_nslices(24.0, 0.7) == 35, "24 / 0.7");
    CHECK(tb_profile_nslices(24.0, 5.0) == 5, "24 / 5");
    CHECK(tb_profile_nslices(1.0, 3.0) == 1, "1 / 3");
    CHECK(tb_profile_nslices(240.0, 2.0) == 120, "240 / 2");
    CHECK(tb_profile_nslices(12.0, 0.5) == 24, "12 / 0.5");
}

/* Two species in a drum L = 4, slices of width 1 (and 0.5), particles by hand. */
static void test_profile(void)
{
    tb_scene sc = fixture_scene(4.0, 10.0, 0.2, 5.0, 0.001);
    sc.nspecies = 2;
    sc.species[1] = sc.species[0];
    strcpy(sc.species[1].name, "b");
    tb_sim s;
    CHECK(fixture_sim(&s, &sc, 5, 1.0) == 0, "fixture");
    /* 0: species 0, d 1, wholly in slice 0
     * 1: species 1, d 1, halves in slices 1 and 2
     * 2: species 0, d 2 at z 3.5: a cap of 0.5 in slice 2, the rest in
     *    slice 3, including the part beyond the plate z = 4
     * 3: species 1, d 0.6 at z 0.1, pressed into the plate z = 0: all in slice 0
     * 4: species 1, d 1.6 at z 2.5 in three slices: caps of 0.3, and the middle */
    double z[5] = {0.5, 2.0, 3.5, 0.1, 2.5}, d[5] = {1.0, 1.0, 2.0, 0.6, 1.6};
    int sp[5] = {0, 1, 0, 1, 1};
    double total = 0.0;
    for (int p = 0; p < 5; p++) {
        s.pos[p] = (tb_vec3){0.3 * p, -1.0, z[p]};
        s.diameter[p] = d[p];
        s.species[p] = sp[p];
        total += sphere(0.5 * d[p]);
    }
    double vol[2 * 4];
    tb_profile_axial(&s, 4, 1.0, vol);
    double want[2][4] = {{sphere(0.5), 0.0, cap(1.0, 0.5), sphere(1.0) - cap(1.0, 0.5)},
                         {sphere(0.3), sphere(0.5) / 2 + cap(0.8, 0.3),
                          sphere(0.5) / 2 + sphere(0.8) - 2 * cap(0.8, 0.3), cap(0.8, 0.3)}};
    double sum = 0.0;
    for (int c = 0; c < 2; c++)
        for (int k = 0; k < 4; k++) {
            sum += vol[c * 4 + k];
            if (want[c][k] == 0.0)
                CHECK(vol[c * 4 + k] == 0.0, "species %d slice %d: %g, expected 0", c, k, vol[c * 4 + k]);
            else
                CHECK(fabs(vol[c * 4 + k] - want[c][k]) <= 1e-13 * want[c][k],
                      "species %d slice %d: %.15g, expected %.15g", c, k, vol[c * 4 + k], want[c][k]);
        }
    CHECK_REL(sum, total, 1e-12);
    /* volume fractions per slice sum to one */
    for (int k = 0; k < 4; k++) {
        double all = vol[k] + vol[4 + k];
        CHECK(all > 0.0, "slice %d empty", k);
        CHECK_ABS(vol[k] / all + vol[4 + k] / all, 1.0, 1e-15);
    }
    CHECK_ABS(vol[0] / (vol[0] + vol[4]), sphere(0.5) / (sphere(0.5) + sphere(0.3)), 1e-15);

    /* width 0.5, 8 slices: the same total, and slice 0's share of particle 0
     * is half its volume */
    double fine[2 * 8];
    tb_profile_axial(&s, 8, 0.5, fine);
    sum = 0.0;
    for (int k = 0; k < 16; k++) sum += fine[k];
    CHECK_REL(sum, total, 1e-12);
    CHECK_REL(fine[0], sphere(0.5) / 2, 1e-14);
    CHECK_REL(fine[8 + 0], sphere(0.3), 1e-14);

    /* a narrower last slice: L = 4, width 1.5 gives 3 slices [0,1.5] [1.5,3] [3,inf) */
    double wide[2 * 3];
    tb_profile_axial(&s, tb_profile_nslices(4.0, 1.5), 1.5, wide);
    CHECK(tb_profile_nslices(4.0, 1.5) == 3, "slices for 4 / 1.5");
    CHECK_REL(wide[2], sphere(1.0) - cap(1.0, 0.5), 1e-13);   /* particle 2 above z = 3 */
    sum = 0.0;
    for (int k = 0; k < 6; k++) sum += wide[k];
    CHECK_REL(sum, total, 1e-12);
    tb_sim_free(&s);
}

int main(void)
{
    test_slab();
    test_nslices();
    test_profile();
    return check_report("test_output_profile");
}
