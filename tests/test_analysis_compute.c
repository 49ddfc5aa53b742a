/* The analysis products' compute steps (analysis/compute.h) on plain
 * arrays, against answers built or computed here: spacetime's majority,
 * the volume-weighted fractions and sparse slices of profiles and radial,
 * surface's columns, radial's free-surface fit, slices parallel to it and
 * angle statistics, render's visibility and axial pixel counts. */
#include "compute.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fails = 0, checks = 0;

#define CHECK(cond, ...)                                             \
    do {                                                             \
        checks++;                                                    \
        if (!(cond)) {                                               \
            fails++;                                                 \
            fprintf(stderr, "test_analysis_compute: FAIL: ");        \
            fprintf(stderr, __VA_ARGS__);                            \
            fprintf(stderr, "\n");                                   \
        }                                                            \
    } while (0)

static void test_majority(void)
{
    enum { K = 3, S = 5 };
    /* slice 0: b; 1: s; 2: m and s equal (the first, m); 3: empty; 4: m */
    double vol[K * S] = {
        3, 0, 0, 0, 1,      /* b */
        1, 1, 2, 0, 5,      /* m */
        1, 4, 2, 0, 0,      /* s */
    };
    signed char major[S];
    double sum[S];
    an_majority(vol, K, S, 1, major, sum);
    const signed char want[S] = {0, 2, 1, AN_NO_MAJORITY, 1};
    const double wsum[S] = {5, 5, 4, 0, 6};
    for (int k = 0; k < S; k++) {
        CHECK(major[k] == want[k], "majority of slice %d: %d, want %d", k, major[k], want[k]);
        CHECK(sum[k] == wsum[k], "volume of slice %d: %g, want %g", k, sum[k], wsum[k]);
    }
    an_majority(vol, K, S, 0, major, sum);
    for (int k = 0; k < S; k++) CHECK(major[k] == AN_NO_MAJORITY, "an invalid sample has no majority (slice %d)", k);
    vol[0] = NAN;
    an_majority(vol, K, S, 1, major, sum);
    CHECK(major[0] == AN_NO_MAJORITY, "a NaN slice has no majority");
}

static void test_fractions(void)
{
    enum { K = 2, S = 4 };
    double acc[K * S] = {30, 0, 50, 0, /* b */ 90, 40, 50, 0 /* m */};
    double phi[K * S], sum[S];
    char keep[S];
    int sparse = an_fractions(acc, K, S, 100, phi, sum, keep);
    CHECK(sparse == 2, "sparse slices: %d, want 2 (40 and 0 under 100)", sparse);
    CHECK(phi[0] == 0.25 && phi[S + 0] == 0.75, "slice 0: %g %g", phi[0], phi[S]);
    CHECK(phi[1] == 0 && phi[S + 1] == 1, "slice 1: %g %g", phi[1], phi[S + 1]);
    CHECK(phi[2] == 0.5 && phi[S + 2] == 0.5, "slice 2: %g %g", phi[2], phi[S + 2]);
    CHECK(phi[3] == 0 && phi[S + 3] == 0 && sum[3] == 0, "an empty slice: 0, 0");
    CHECK(keep[0] && !keep[1] && keep[2] && !keep[3], "keep: %d %d %d %d", keep[0], keep[1], keep[2], keep[3]);
}

static void test_surface_columns(void)
{
    /* 7 samples into 3 columns: runs of 3, 2, 2 */
    const int want[7] = {0, 0, 0, 1, 1, 2, 2};
    for (int i = 0; i < 7; i++)
        CHECK(an_surface_column(i, 7, 3) == want[i], "sample %d: column %d, want %d", i, an_surface_column(i, 7, 3),
              want[i]);
    for (int i = 0; i < 5; i++) CHECK(an_surface_column(i, 5, 5) == i, "one column per sample");
    enum { S = 2, NC = 3 };
    /* column 1 holds no sample (both its samples missing) */
    double acc_sp[NC * S] = {1, 0, 0, 0, 3, 2}, acc_all[NC * S] = {4, 0, 0, 0, 4, 8};
    double rev_sum[NC] = {3, 0, 13}, rev[NC], phi[NC * S];
    int n[NC] = {3, 0, 2};
    int nx = an_surface_columns(acc_sp, acc_all, rev_sum, n, NC, S, rev, phi);
    CHECK(nx == 2, "columns with samples: %d", nx);
    CHECK(rev[0] == 1 && rev[1] == 6.5, "mean revolutions %g %g", rev[0], rev[1]);
    CHECK(phi[0] == 0.25 && phi[1] == 0 && phi[2] == 0.75 && phi[3] == 0.25, "column fractions %g %g %g %g", phi[0],
          phi[1], phi[2], phi[3]);
}

/* Simpson's rule of a disk's area over [a, b] (exact for the quadratic). */
static double simpson_disk(double r, double a, double b)
{
    if (a < -r) a = -r;
    if (b > r) b = r;
    if (!(a < b)) return 0;
    int m = 32;
    double h = (b - a) / m, s = 0;
    for (int i = 0; i <= m; i++) {
        double t = a + i * h;
        s += M_PI * (r * r - t * t) * (i == 0 || i == m ? 1 : i % 2 ? 4 : 2);
    }
    return s * h / 3;
}

static void test_radial(void)
{
    /* a bed whose sphere tops touch y = m x + c: one sphere every 0.25 in x */
    enum { N = 81 };
    float pos[3 * N];
    double diam[N];
    double m = tan(25 * M_PI / 180), c = 1.5;
    for (int p = 0; p < N; p++) {
        double x = -10 + 0.25 * p;
        diam[p] = 1;
        pos[3 * p] = (float)x;
        pos[3 * p + 1] = (float)(m * x + c - 0.5);
        pos[3 * p + 2] = 0;
    }
    double slope, c0, xa, xb;
    CHECK(an_surface_fit(pos, diam, N, 1.0, &slope, &c0, &xa, &xb) == 0, "the fit");
    CHECK(fabs(atan(slope) * 180 / M_PI - 25) < 1e-4, "fitted angle %.6f, want 25", atan(slope) * 180 / M_PI);
    CHECK(fabs((xb - xa) - 2.0 / 3.0 * 21) < 1e-5, "the inner 2/3 of the span: %g", xb - xa);
    CHECK(an_surface_fit(pos, diam, 1, 1.0, &slope, &c0, &xa, &xb) == -1, "one sphere: no fit");

    /* slices parallel to a horizontal surface: spheres at known heights */
    float bed[3 * 4] = {0, 0.3f, 0, 1, 2.0f, 0, -1, -1.5f, 0, 50, 0, 0};
    double d4[4] = {1, 0.8, 1.2, 1};
    int s4[4] = {0, 1, 0, 1};
    an_radial_grid g;
    an_radial_grid_of(bed, d4, 4, 0, 1.2, 1.0, &g);
    double reach = 50 + 1;   /* the farthest sphere: |(50, 0)| + d */
    CHECK(g.kmin == (int)floor(-reach) - 1 && g.nk == (int)ceil(reach) + 1 - g.kmin, "grid %d %d", g.kmin, g.nk);
    double *acc = calloc(2 * (size_t)g.nk, sizeof *acc);
    /* the region: x in [-2, 2] (the sphere at x = 50 is outside it) */
    an_radial_accumulate(bed, d4, s4, 4, 0.0, 5.0, -2, 2, &g, acc);
    int bad = 0;
    for (int i = 0; i < g.nk; i++) {
        int k = i + g.kmin;
        double ref[2] = {0, 0};
        for (int p = 0; p < 3; p++) {
            double u = bed[3 * p + 1];
            ref[s4[p]] += simpson_disk(0.5 * d4[p], k - u, k + 1 - u);
        }
        for (int s = 0; s < 2; s++)
            if (fabs(acc[(size_t)s * g.nk + i] - ref[s]) > 1e-12) bad++;
    }
    CHECK(bad == 0, "slab volumes parallel to the surface: %d differ from Simpson's", bad);
    int i0, i1;
    an_occupied(acc, 2, g.nk, &i0, &i1);
    CHECK(i0 + g.kmin == -3 && i1 + g.kmin == 2, "occupied slices %d..%d, want -3..2", i0 + g.kmin, i1 + g.kmin);
    /* tilted: a sphere on the surface line's normal through the axis */
    memset(acc, 0, 2 * (size_t)g.nk * sizeof *acc);
    double th = 30 * M_PI / 180;
    float one[3] = {(float)(-3 * sin(th)), (float)(3 * cos(th)), 0};
    double d1 = 1;
    int s1 = 0;
    an_radial_accumulate(one, &d1, &s1, 1, tan(th), 0.0, -2, 2, &g, acc);
    double tot = 0;
    for (int i = 0; i < g.nk; i++) tot += acc[i];
    int k3 = 3 - g.kmin, k2 = 2 - g.kmin;
    CHECK(fabs(tot - M_PI / 6) < 1e-12 && fabs(acc[k3] - M_PI / 12) < 1e-6 && fabs(acc[k2] - M_PI / 12) < 1e-6,
          "a sphere at u = 3 on a 30 degree surface: halves in slices 2 and 3 (%g %g, total %g)", acc[k2], acc[k3],
          tot);
    free(acc);

    double mean, sd;
    double v[4] = {29.6, 30.0, 30.4, 31.0}, s = 0, q = 0;
    for (int i = 0; i < 4; i++) { s += v[i]; q += v[i] * v[i]; }
    an_mean_sd(s, q, 4, &mean, &sd);
    double ref_sd = 0;
    for (int i = 0; i < 4; i++) ref_sd += (v[i] - 30.25) * (v[i] - 30.25);
    ref_sd = sqrt(ref_sd / 3);
    CHECK(fabs(mean - 30.25) < 1e-12 && fabs(sd - ref_sd) < 1e-9, "mean %g sd %g, want 30.25 %g", mean, sd, ref_sd);
    an_mean_sd(30, 900, 1, &mean, &sd);
    CHECK(mean == 30 && sd == 0, "one value: sd 0");
}

static void test_render_counts(void)
{
    /* a 6 x 4 image; the camera's rectangle is columns 1..4, rows 0..3 */
    enum { W = 6, H = 4, N = 4 };
    int who[W * H] = {
        0, 0, 1, 1, -1, 3,
        0, 0, 1, 1, -1, 3,
        -1, 2, 2, -1, -1, 3,
        -1, -1, -1, -1, -1, 3,
    };
    an_image im = {W, H, NULL, NULL, who};
    an_camera cam = {AN_VIEW_TOP, 0.0, 0.0, 1.0, 1, 0, 4, 4};
    int species[N] = {0, 1, 1, 2};
    unsigned char keep[N] = {1, 1, 1, 0};
    long long drawn[AN_MAX_SPECIES], seen[AN_MAX_SPECIES], pix[AN_MAX_SPECIES];
    an_visible_counts(&im, &cam, species, N, keep, drawn, seen, pix);
    /* in columns 1..4: particle 0 owns 2 pixels, 1 owns 4, 2 owns 2; 3 is outside */
    CHECK(drawn[0] == 1 && drawn[1] == 2 && drawn[2] == 0, "drawn %lld %lld %lld", drawn[0], drawn[1], drawn[2]);
    CHECK(seen[0] == 1 && seen[1] == 2 && seen[2] == 0, "seen %lld %lld %lld", seen[0], seen[1], seen[2]);
    CHECK(pix[0] == 2 && pix[1] == 6 && pix[2] == 0, "pixels %lld %lld %lld", pix[0], pix[1], pix[2]);
    /* axial slices of 1 d: pixel column i is at z = u0 + (i + 0.5 - x0) / scale */
    long long ap[3 * AN_MAX_SPECIES];
    an_axial_pixels(&im, &cam, species, 3, ap);
    CHECK(ap[0 * AN_MAX_SPECIES + 0] == 2 && ap[0 * AN_MAX_SPECIES + 1] == 1, "slice 0: %lld %lld", ap[0],
          ap[1]);
    CHECK(ap[1 * AN_MAX_SPECIES + 1] == 3 && ap[1 * AN_MAX_SPECIES + 0] == 0, "slice 1: %lld",
          ap[AN_MAX_SPECIES + 1]);
    CHECK(ap[2 * AN_MAX_SPECIES + 1] == 2, "slice 2: %lld", ap[2 * AN_MAX_SPECIES + 1]);
    long long total = 0;
    for (int i = 0; i < 3 * AN_MAX_SPECIES; i++) total += ap[i];
    CHECK(total == 8, "every covered pixel of columns 1..3 in one slice: %lld", total);

    float pos[3 * N] = {0, 0, 1.0f, 0, 0, 1.5f, 0, 0, 2.0f, 0, 0, 2.5f};
    unsigned char k2[N];
    an_keep_slab(pos, N, 1.5, 2.5, k2);
    CHECK(!k2[0] && k2[1] && k2[2] && !k2[3], "the slab [1.5, 2.5)");
    an_keep_species(species, N, 1, k2);
    CHECK(!k2[0] && k2[1] && k2[2] && !k2[3], "species 1 alone");
    an_keep_species(species, N, -1, k2);
    CHECK(k2[0] && k2[1] && k2[2] && k2[3], "all species");
}

int main(void)
{
    test_majority();
    test_fractions();
    test_surface_columns();
    test_radial();
    test_render_counts();
    if (fails) {
        fprintf(stderr, "test_analysis_compute: %d of %d checks failed\n", fails, checks);
        return 1;
    }
    printf("test_analysis_compute: %d checks passed\n", checks);
    return 0;
}
