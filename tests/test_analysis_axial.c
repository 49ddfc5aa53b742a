/* The analysis' axial profiles from positions (analysis/axial.c), against
 * computations written here: each sphere's volume in each slice by
 * composite Simpson integration of its disk area pi (r^2 - (t - zc)^2) over
 * the part of the slice it spans (Simpson's rule is exact for that
 * quadratic, so the two agree to round-off only if the closed form is
 * right), each sphere's volumes summing to 4/3 pi r^3, the end slices open
 * beyond the plates, and the slice count of a drum; and the engine's own
 * profile (engine/io/profile.c, what observables/axial_volume records) of the
 * same spheres: the same numbers, bit for bit. */
#include "axial.h"
#include "profile.h"
#include "scene_fixture.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static int fails = 0, checks = 0;

static void check(int ok, const char *what, double got, double want)
{
    checks++;
    if (!ok) {
        fails++;
        fprintf(stderr, "test_analysis_axial: FAIL: %s: got %.17g, want %.17g\n", what, got, want);
    }
}

static uint64_t rng = 88172645463325252ULL;
static double uniform(void)   /* xorshift64 */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* Simpson's rule with m panels of pi (r^2 - (t - zc)^2) over [a, b]. */
static double simpson_disk(double r, double zc, double a, double b, int m)
{
    if (!(a < b)) return 0;
    double h = (b - a) / m, s = 0;
    for (int i = 0; i <= m; i++) {
        double t = a + i * h, u = t - zc, f = M_PI * (r * r - u * u);
        s += f * (i == 0 || i == m ? 1 : i % 2 ? 4 : 2);
    }
    return s * h / 3;
}

static void random_bed(double L, double width)
{
    enum { N = 400, K = 3 };
    double z[N], d[N];
    int sp[N];
    int S = an_axial_nslices(L, width);
    for (int p = 0; p < N; p++) {
        d[p] = 0.8 + 1.6 * uniform();
        z[p] = -0.5 + (L + 1) * uniform();   /* some pressed into the end plates, some past them */
        sp[p] = p % K;
    }
    z[0] = 2 * width + 0.5 * d[0];           /* touching a slice plane from above */
    z[1] = 3 * width - 0.5 * d[1];           /* and from below */
    double *vol = calloc((size_t)K * S, sizeof *vol), *ref = calloc((size_t)K * S, sizeof *ref);
    an_axial_volumes(z, d, sp, N, K, S, width, vol);
    double total = 0, err_total = 0;
    for (int p = 0; p < N; p++) {
        double r = 0.5 * d[p], whole = 4.0 / 3.0 * M_PI * r * r * r, sum = 0;
        for (int k = 0; k < S; k++) {
            double z0 = k == 0 ? -INFINITY : k * width, z1 = k == S - 1 ? INFINITY : (k + 1) * width;
            double v = simpson_disk(r, z[p], fmax(z0, z[p] - r), fmin(z1, z[p] + r), 64);
            ref[sp[p] * S + k] += v;
            sum += v;
        }
        check(fabs(sum - whole) < 1e-12 * whole, "Simpson sums to the sphere (the test's own integration)", sum,
              whole);
        total += whole;
    }
    for (int i = 0; i < K * S; i++) {
        check(fabs(vol[i] - ref[i]) < 1e-12 * (1 + ref[i]), "slice volume against Simpson", vol[i], ref[i]);
        err_total += vol[i];
    }
    check(fabs(err_total - total) < 1e-11 * total, "all slices hold all the spheres", err_total, total);
    free(vol);
    free(ref);
}

/* The engine's tb_profile_axial and tb_profile_nslices on the same spheres
 * and drums: identical. */
static void engine_agreement(void)
{
    enum { N = 600, K = 3 };
    double L = 24, width = 1;
    tb_scene sc = fixture_scene(L, 16, 0.2, 5, 0.001);
    sc.nspecies = K;
    for (int c = 1; c < K; c++) sc.species[c] = sc.species[0];
    tb_sim sim;
    if (fixture_sim(&sim, &sc, N, 1.0) != 0) {
        check(0, "the engine's fixture", 0, 0);
        return;
    }
    double z[N], d[N];
    int sp[N];
    for (int p = 0; p < N; p++) {
        d[p] = 0.9 + 1.5 * uniform();
        z[p] = -0.3 + (L + 0.6) * uniform();
        sp[p] = (int)(uniform() * K);
        sim.pos[p] = (tb_vec3){0, 0, z[p]};
        sim.diameter[p] = d[p];
        sim.species[p] = sp[p];
    }
    double widths[3] = {1.0, 0.7, 2.5};
    for (int i = 0; i < 3; i++) {
        width = widths[i];
        int S = an_axial_nslices(L, width);
        check(S == (int)tb_profile_nslices(L, width), "slice count as the engine's", S,
              (double)tb_profile_nslices(L, width));
        double *mine = malloc(sizeof *mine * K * (size_t)S), *eng = malloc(sizeof *eng * K * (size_t)S);
        an_axial_volumes(z, d, sp, N, K, S, width, mine);
        tb_profile_axial(&sim, S, width, eng);
        int differ = 0;
        for (int k = 0; k < K * S; k++) differ += mine[k] != eng[k];
        check(differ == 0, "volumes bit-identical to the engine's (differing entries)", differ, 0);
        free(mine);
        free(eng);
    }
    const double lengths[] = {12, 12.5, 0.3, 7.7, 240, 1e-3};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 3; j++)
            check(an_axial_nslices(lengths[i], widths[j]) == (int)tb_profile_nslices(lengths[i], widths[j]),
                  "slice count as the engine's", an_axial_nslices(lengths[i], widths[j]),
                  (double)tb_profile_nslices(lengths[i], widths[j]));
    tb_sim_free(&sim);
}

int main(void)
{
    /* one sphere: cut in half by a plane, and whole in a slice */
    double z = 3.0, d = 1.0;
    int s = 0;
    double vol[8];
    an_axial_volumes(&z, &d, &s, 1, 1, 8, 1.0, vol);
    check(fabs(vol[2] - M_PI / 12) < 1e-15 && fabs(vol[3] - M_PI / 12) < 1e-15, "half spheres", vol[2], M_PI / 12);
    z = 3.5;
    an_axial_volumes(&z, &d, &s, 1, 1, 8, 1.0, vol);
    check(fabs(vol[3] - M_PI / 6) < 1e-15 && vol[2] == 0 && vol[4] == 0, "a sphere within one slice", vol[3], M_PI / 6);
    /* pressed into the plates: counted whole in the end slices */
    z = -0.2;
    an_axial_volumes(&z, &d, &s, 1, 1, 8, 1.0, vol);
    check(fabs(vol[0] - M_PI / 6) < 1e-15, "a sphere past z = 0 counts whole in slice 0", vol[0], M_PI / 6);
    z = 8.3;
    an_axial_volumes(&z, &d, &s, 1, 1, 8, 1.0, vol);
    check(fabs(vol[7] - M_PI / 6) < 1e-15, "a sphere past z = L counts whole in the last slice", vol[7], M_PI / 6);
    /* a cap: height h of a unit sphere has pi h^2 (3 r - h) / 3 */
    z = 1.3;
    an_axial_volumes(&z, &d, &s, 1, 1, 8, 1.0, vol);
    double h = 0.2, cap = M_PI * h * h * (3 * 0.5 - h) / 3;
    check(fabs(vol[0] - cap) < 1e-15 && fabs(vol[1] - (M_PI / 6 - cap)) < 1e-15, "a spherical cap", vol[0], cap);

    /* the slice count */
    check(an_axial_nslices(12, 1) == 12, "12 / 1", an_axial_nslices(12, 1), 12);
    check(an_axial_nslices(12.5, 1) == 13, "12.5 / 1", an_axial_nslices(12.5, 1), 13);
    check(an_axial_nslices(0.3, 1) == 1, "0.3 / 1", an_axial_nslices(0.3, 1), 1);
    check(an_axial_nslices(0.3, 0.1) == 3, "0.3 / 0.1", an_axial_nslices(0.3, 0.1), 3);
    check(an_axial_nslices(1e9, 1) == -1, "too many slices", an_axial_nslices(1e9, 1), -1);
    double lo, hi;
    an_axial_slice(12.5, 1, 13, 12, &lo, &hi);
    check(lo == 12 && hi == 12.5, "the last slice ends at L", hi, 12.5);

    random_bed(12.0, 1.0);
    random_bed(24.0, 0.7);
    random_bed(5.3, 2.5);
    engine_agreement();
    if (fails) {
        fprintf(stderr, "test_analysis_axial: %d of %d checks failed\n", fails, checks);
        return 1;
    }
    printf("test_analysis_axial: %d checks passed\n", checks);
    return 0;
}
