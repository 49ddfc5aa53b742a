/* The initial state: the generator's reference vectors; the lattice fill of
 * the paper's runs (N, populations, placement, speeds, reproducibility, the
 * growth start); the CSV fill (a good file, a lattice round trip, and every
 * kind of bad row refused with file:line). */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "fill.h"
#include "rng.h"
#include "scene.h"

static char tmpdir[256];

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) { perror(path); exit(2); }
    fputs(text, f);
    fclose(f);
}

/* The paper's model (MODEL.md) in a drum of length L, diameter D; fill is the
 * body of the [fill] section. */
static int paper_scene(tb_scene *sc, const char *name, double L, double D, const char *fill,
                       tb_error *err)
{
    char text[4096], path[512];
    snprintf(text, sizeof text,
             "[drum]\nlength = %.17g\ndiameter = %.17g\nomega = 0.2\ngravity = 5\n"
             "[contact]\nkn = 1000\ngamma_n = 5\nkg = 500\n"
             "[species b]\ndiameter = 2.244924097\ngamma_s = 10\nmu = 0.5\n"
             "[species m]\ndiameter = 1.459200663\ngamma_s = 6\nmu = 0.3\n"
             "[species s]\ndiameter = 1.122462048\ngamma_s = 2\nmu = 0.1\n"
             "[fill]\n%s\n[run]\ndt = auto\nrevolutions = 1\n", L, D, fill);
    snprintf(path, sizeof path, "%s/%s.scene", tmpdir, name);
    write_text(path, text);
    return tb_scene_load(path, sc, err);
}

static void check_rng(void)
{
    /* splitmix64 from 0 (Vigna's published outputs) fills the state */
    uint64_t st[4];
    tb_rng_seed(st, 0);
    CHECK(st[0] == 0xe220a8397b1dcdafu && st[1] == 0x6e789e6aa1b965f4u &&
          st[2] == 0x06c45d188009454fu && st[3] == 0xf88bb8a8724c81ecu, "splitmix64 seeding");
    /* xoshiro256** from {1, 2, 3, 4}: the reference implementation's outputs */
    uint64_t x[4] = {1, 2, 3, 4};
    const uint64_t want[] = {11520u, 0u, 1509978240u, 1215971899390074240u,
                             1216172134540287360u, 607988272756665600u, 16172922978634559625u,
                             8476171486693032832u, 10595114339597558777u, 2904607092377533576u};
    for (int k = 0; k < 10; k++) {
        uint64_t r = tb_rng_next(x);
        CHECK(r == want[k], "xoshiro output %d = %llu", k, (unsigned long long)r);
    }
    tb_rng_seed(st, 42);
    CHECK(tb_rng_next(st) == 1546998764402558742u, "seed 42");
    double lo = 1, hi = 0;
    for (int k = 0; k < 100000; k++) {
        double u = tb_rng_uniform(st);
        lo = fmin(lo, u);
        hi = fmax(hi, u);
    }
    CHECK(lo >= 0 && lo < 1e-3 && hi < 1 && hi > 1 - 1e-3, "uniform in [%g, %g]", lo, hi);
}

static double mean_cube(const tb_species *sp)
{
    double d = sp->diameter, lo = d - sp->spread;
    return (d * d * d * d - lo * lo * lo * lo) / (4 * sp->spread);
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Everything a lattice fill promises. */
static void check_lattice(const char *name, double L, double D, double rho, int64_t want_n)
{
    char fill[256];
    snprintf(fill, sizeof fill, "lattice_density = %.17g\nseed = 1\ninitial_speed = 0.5", rho);
    tb_scene sc;
    tb_error err = {""};
    int rc = paper_scene(&sc, name, L, D, fill, &err);
    CHECK(rc == TB_OK, "%s: %s", name, err.msg);
    if (rc) return;
    tb_sim s;
    rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_OK, "%s: %s", name, err.msg);
    if (rc) return;
    CHECK(s.n == want_n, "%s: N = %lld, expected %lld", name, (long long)s.n, (long long)want_n);

    /* populations: equal volumes, as close as integer counts allow */
    int64_t count[TB_MAX_SPECIES] = {0};
    double vol[TB_MAX_SPECIES] = {0};
    for (int64_t p = 0; p < s.n; p++) {
        count[s.species[p]]++;
        vol[s.species[p]] += pow(s.diameter[p], 3);
    }
    double wsum = 0, total = 0;
    for (int c = 0; c < sc.nspecies; c++) wsum += 1.0 / mean_cube(&sc.species[c]);
    for (int c = 0; c < sc.nspecies; c++) {
        double quota = (double)s.n / mean_cube(&sc.species[c]) / wsum;
        CHECK(fabs((double)count[c] - quota) < 1.0, "%s: N_%s = %lld, quota %.3f", name,
              sc.species[c].name, (long long)count[c], quota);
        total += vol[c];
    }
    for (int c = 0; c < sc.nspecies; c++)   /* actual volumes: random diameters, so 2% */
        CHECK_REL(vol[c], total / sc.nspecies, 0.02);

    double a = cbrt(1.0 / rho), R = 0.5 * D, db = sc.species[0].diameter;
    double scale0 = fmin(1.0, 0.95 * a / s.dmax);
    CHECK(s.grow_scale0 == scale0, "%s: grow_scale0 %g, expected %g", name, s.grow_scale0, scale0);
    CHECK(s.grow_steps == (int64_t)ceil(2.0 / sc.dt), "%s: grow_steps %lld", name, (long long)s.grow_steps);

    int inside = 1, speeds = 1, sizes = 1, masses = 1, ids = 1, onsite = 1;
    double vsum[3] = {0, 0, 0};
    int64_t *cell = malloc((size_t)s.n * sizeof *cell);
    for (int64_t p = 0; p < s.n; p++) {
        tb_vec3 r = s.pos[p], v = s.vel[p], w = s.omega[p];
        const tb_species *sp = &sc.species[s.species[p]];
        double rho_p = sqrt(r.x * r.x + r.y * r.y), d = s.diameter[p], dc = s.dcontact[p];
        /* a site at least d_b from the wall, and the starting size clear of
         * the wall and the plates */
        if (rho_p > R - db + 1e-9 || rho_p + 0.5 * dc > R || r.z < 0.5 * dc || r.z > L - 0.5 * dc)
            inside = 0;
        if (fabs(sqrt(v.x * v.x + v.y * v.y + v.z * v.z) - 0.5) > 1e-12 || w.x || w.y || w.z) speeds = 0;
        if (d > sp->diameter || d < sp->diameter - sp->spread || dc != d * scale0 || dc > 0.95 * a * (1 + 1e-15))
            sizes = 0;
        if (s.mass[p] != d * d * d) masses = 0;
        if (s.id[p] != p) ids = 0;
        vsum[0] += v.x; vsum[1] += v.y; vsum[2] += v.z;
        /* on the lattice: (i+1/2)a etc., each site once */
        double fi = r.x / a - 0.5, fj = r.y / a - 0.5, fk = r.z / a - 0.5;
        if (fabs(fi - round(fi)) > 1e-9 || fabs(fj - round(fj)) > 1e-9 || fabs(fk - round(fk)) > 1e-9)
            onsite = 0;
        cell[p] = ((int64_t)round(fk) * 4096 + (int64_t)round(fj) + 2048) * 4096 + (int64_t)round(fi) + 2048;
    }
    qsort(cell, (size_t)s.n, sizeof *cell, cmp_i64);
    int unique = 1;
    for (int64_t p = 1; p < s.n; p++) if (cell[p] == cell[p - 1]) unique = 0;
    free(cell);
    CHECK(inside, "%s: a particle is outside the drum", name);
    CHECK(speeds, "%s: a speed differs from initial_speed or a spin is not zero", name);
    CHECK(sizes, "%s: a diameter or starting diameter out of range", name);
    CHECK(masses, "%s: masses not set", name);
    CHECK(ids, "%s: ids are not 0..n-1", name);
    CHECK(onsite && unique, "%s: a particle off the lattice (%d) or two on one site (%d)", name, onsite, unique);
    for (int k = 0; k < 3; k++)   /* isotropic directions: |mean| ~ 0.5/sqrt(3N) */
        CHECK(fabs(vsum[k] / (double)s.n) < 5 * 0.5 / sqrt(3.0 * (double)s.n), "%s: mean velocity %d = %g",
              name, k, vsum[k] / (double)s.n);

    /* the same seed gives the same state; another seed another */
    tb_sim t;
    rc = tb_fill(&t, &sc, &err);
    CHECK(rc == TB_OK && t.n == s.n, "%s: refill", name);
    if (rc == TB_OK) {
        size_t n = (size_t)s.n;
        CHECK(!memcmp(s.species, t.species, n * sizeof *s.species) &&
              !memcmp(s.diameter, t.diameter, n * sizeof *s.diameter) &&
              !memcmp(s.dcontact, t.dcontact, n * sizeof *s.dcontact) &&
              !memcmp(s.pos, t.pos, n * sizeof *s.pos) && !memcmp(s.vel, t.vel, n * sizeof *s.vel) &&
              !memcmp(s.rng, t.rng, sizeof s.rng), "%s: same seed, different state", name);
        tb_sim_free(&t);
    }
    tb_scene other = sc;
    other.seed = 2;
    rc = tb_fill(&t, &other, &err);
    CHECK(rc == TB_OK && t.n == s.n, "%s: refill with seed 2", name);
    if (rc == TB_OK) {
        size_t n = (size_t)s.n;
        CHECK(memcmp(s.species, t.species, n * sizeof *s.species) &&
              memcmp(s.diameter, t.diameter, n * sizeof *s.diameter) &&
              memcmp(s.vel, t.vel, n * sizeof *s.vel), "%s: seed 2 gives the state of seed 1", name);
        tb_sim_free(&t);
    }
    tb_sim_free(&s);
}

/* A small drum: no two particles closer than the spacing, by brute force. */
static void check_small_lattice(void)
{
    tb_scene sc;
    tb_error err = {""};
    int rc = paper_scene(&sc, "demo", 24, 16, "lattice_density = 0.25\nseed = 3", &err);
    CHECK(rc == TB_OK, "%s", err.msg);
    if (rc) return;
    tb_sim s;
    rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_OK && s.n > 100 && s.n < 1000, "demo: n = %lld %s", (long long)s.n, err.msg);
    if (rc) return;
    double a = cbrt(4.0), dmin = INFINITY;
    for (int64_t p = 0; p < s.n; p++)
        for (int64_t q = p + 1; q < s.n; q++) {
            double dx = s.pos[p].x - s.pos[q].x, dy = s.pos[p].y - s.pos[q].y, dz = s.pos[p].z - s.pos[q].z;
            dmin = fmin(dmin, sqrt(dx * dx + dy * dy + dz * dz));
        }
    CHECK(dmin >= a * (1 - 1e-12), "closest pair %g, spacing %g", dmin, a);
    tb_sim_free(&s);

    /* no growth asked for: none */
    rc = paper_scene(&sc, "nogrow", 24, 16, "lattice_density = 0.25\nseed = 3\ngrow_time = 0", &err);
    CHECK(rc == TB_OK, "%s", err.msg);
    if (rc == TB_OK && tb_fill(&s, &sc, &err) == TB_OK) {
        CHECK(s.grow_scale0 == 1.0 && s.grow_steps == 0 && s.dcontact[0] == s.diameter[0], "grow_time 0");
        tb_sim_free(&s);
    }
    /* a spacing that clears the biggest particle: no growth either */
    rc = paper_scene(&sc, "sparse", 24, 16, "lattice_density = 0.05\nseed = 3", &err);
    if (rc == TB_OK && tb_fill(&s, &sc, &err) == TB_OK) {
        CHECK(s.grow_scale0 == 1.0 && s.grow_steps == 0, "sparse: scale %g steps %lld", s.grow_scale0,
              (long long)s.grow_steps);
        tb_sim_free(&s);
    }
    /* a drum too narrow for a site, and one too short for a layer */
    const double narrow[][2] = {{24, 5}, {1, 16}};
    for (int k = 0; k < 2; k++) {
        rc = paper_scene(&sc, "empty", narrow[k][0], narrow[k][1], "lattice_density = 0.25\nseed = 3", &err);
        CHECK(rc == TB_OK, "%s", err.msg);
        if (rc) continue;
        memset(&s, 0, sizeof s);
        rc = tb_fill(&s, &sc, &err);
        CHECK(rc == TB_EINVAL && strstr(err.msg, "empty drum") && strstr(err.msg, sc.path),
              "empty lattice: rc %d, %s", rc, err.msg);
        if (rc == TB_OK) tb_sim_free(&s);
    }
}

/* ---- CSV -------------------------------------------------------------------- */

/* A scene in tmpdir reading `csv` (written to name.csv). */
static int csv_scene(tb_scene *sc, const char *name, const char *csv, tb_error *err)
{
    char path[512], fill[300];
    snprintf(path, sizeof path, "%s/%s.csv", tmpdir, name);
    write_text(path, csv);
    snprintf(fill, sizeof fill, "particles = %s.csv\nseed = 5", name);
    return paper_scene(sc, name, 24, 16, fill, err);
}

static void check_csv_good(void)
{
    const char *csv =
        "species,d,x,y,z,vx,vy,vz,wx,wy,wz\n"
        "# a comment\n"
        "\n"
        "b, 2.2, 0, 0, 5, 0.1, 0.2, 0.3, 0, 0, 1\n"
        "s,1.0,3,-2,10,0,0,0,0.5,0,0\r\n"
        "m,1.4,-6.4,0,23.4,1,1,1,0,0,0\n";   /* slightly into the wall and a plate: a contact */
    tb_scene sc;
    tb_error err = {""};
    int rc = csv_scene(&sc, "good", csv, &err);
    CHECK(rc == TB_OK, "%s", err.msg);
    if (rc) return;
    tb_sim s;
    rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_OK, "good CSV refused: %s", err.msg);
    if (rc) return;
    CHECK(s.n == 3, "n = %lld", (long long)s.n);
    CHECK(s.species[0] == 0 && s.species[1] == 2 && s.species[2] == 1, "species");
    CHECK(s.diameter[0] == 2.2 && s.dcontact[0] == 2.2 && s.diameter[1] == 1.0, "diameters");
    CHECK(s.pos[1].x == 3 && s.pos[1].y == -2 && s.pos[1].z == 10, "position");
    CHECK(s.vel[0].x == 0.1 && s.vel[0].y == 0.2 && s.vel[0].z == 0.3, "velocity");
    CHECK(s.omega[0].z == 1 && s.omega[1].x == 0.5, "spin");
    CHECK(s.id[2] == 2 && s.grow_scale0 == 1.0 && s.grow_steps == 0, "ids, no growth");
    CHECK(s.mass[0] == 2.2 * 2.2 * 2.2, "mass");
    uint64_t st[4];
    tb_rng_seed(st, 5);
    CHECK(!memcmp(st, s.rng, sizeof st), "rng seeded from [fill] seed");
    tb_sim_free(&s);

    /* no header */
    rc = csv_scene(&sc, "noheader", "s,1.0,3,-2,10,0,0,0,0,0,0\n", &err);
    if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_OK && s.n == 1, "headerless CSV: %s", err.msg);
    if (rc == TB_OK) tb_sim_free(&s);
}

/* A lattice written out (at its starting sizes, which clear the plates) and
 * read back is the same state, and a big file's coincidence check is quick. */
static void check_csv_round_trip(void)
{
    tb_scene sc;
    tb_error err = {""};
    if (paper_scene(&sc, "lat", 120, 40, "lattice_density = 0.4\nseed = 9", &err)) return;
    tb_sim s;
    if (tb_fill(&s, &sc, &err)) return;
    char path[512];
    snprintf(path, sizeof path, "%s/big.csv", tmpdir);
    FILE *f = fopen(path, "w");
    for (int64_t p = 0; p < s.n; p++) {
        const tb_vec3 *r = &s.pos[p], *v = &s.vel[p];
        fprintf(f, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,0,0,0\n", sc.species[s.species[p]].name,
                s.dcontact[p], r->x, r->y, r->z, v->x, v->y, v->z);
    }
    fclose(f);
    tb_scene sc2;
    if (paper_scene(&sc2, "big", 120, 40, "particles = big.csv", &err)) { tb_sim_free(&s); return; }
    tb_sim t;
    int rc = tb_fill(&t, &sc2, &err);
    CHECK(rc == TB_OK && t.n == s.n, "round trip: %s", err.msg);
    if (rc == TB_OK) {
        size_t n = (size_t)s.n;
        CHECK(!memcmp(s.species, t.species, n * sizeof *s.species) &&
              !memcmp(s.dcontact, t.diameter, n * sizeof *s.diameter) &&
              !memcmp(s.pos, t.pos, n * sizeof *s.pos) && !memcmp(s.vel, t.vel, n * sizeof *s.vel),
              "round trip changed the state");
        CHECK(t.dcontact[7] == t.diameter[7] && t.grow_steps == 0, "CSV: no growth");
        tb_sim_free(&t);
    }
    /* one more particle near the 1000th, on the last line */
    f = fopen(path, "a");
    fprintf(f, "s,1,%.17g,%.17g,%.17g,0,0,0,0,0,0\n", s.pos[999].x + 0.01, s.pos[999].y, s.pos[999].z);
    fclose(f);
    rc = tb_fill(&t, &sc2, &err);
    char where[600];
    snprintf(where, sizeof where, "%s:%lld: ", path, (long long)s.n + 1);
    CHECK(rc == TB_EINVAL && !strncmp(err.msg, where, strlen(where)) && strstr(err.msg, "line 1000 "),
          "coincident at the end: %s", err.msg);
    if (rc == TB_OK) tb_sim_free(&t);
    tb_sim_free(&s);
}

typedef struct csv_case {
    const char *what, *csv;
    int line;
    const char *word;
} csv_case;

static const csv_case bad_csv[] = {
    {"too few columns", "species,d,x,y,z,vx,vy,vz,wx,wy,wz\nb,2,0,0,5,0,0,0,0,0\n", 2, "10 columns"},
    {"too many columns", "b,2,0,0,5,0,0,0,0,0,0\nb,2,0,0,12,0,0,0,0,0,0,0\n", 2, "12 columns"},
    {"not a number", "b,2,0,0,5,0,0,0,0,0,0\n# c\ns,1,3,x,10,0,0,0,0,0,0\n", 3, "y: number expected"},
    {"trailing garbage", "s,1,3,0,10,0,0,0,0,0,0q\n", 1, "wz: number expected"},
    {"empty field", "s,1,3,0,10,0,,0,0,0,0\n", 1, "vy: number expected"},
    {"not finite", "s,1,3,0,10,nan,0,0,0,0,0\n", 1, "vx: finite"},
    {"infinite", "s,1,3,0,10,0,0,0,0,0,inf\n", 1, "wz: finite"},
    {"unknown species", "\nq,1,3,0,10,0,0,0,0,0,0\n", 2, "unknown species \"q\""},
    {"zero diameter", "s,0,3,0,10,0,0,0,0,0,0\n", 1, "d: must be > 0"},
    {"negative diameter", "s,-1,3,0,10,0,0,0,0,0,0\n", 1, "d: must be > 0"},
    {"centre outside", "s,1,3,0,10,0,0,0,0,0,0\ns,1,0,8.5,10,0,0,0,0,0,0\n", 2, "outside the drum"},
    {"into the wall", "s,1,0,7.95,10,0,0,0,0,0,0\n", 1, "curved wall"},
    {"into the plate z=0", "s,1,0,0,0.05,0,0,0,0,0,0\n", 1, "z = 0"},
    {"into the plate z=L", "s,1,0,0,23.95,0,0,0,0,0,0\n", 1, "z = L"},
    {"behind a plate", "s,1,0,0,-0.1,0,0,0,0,0,0\n", 1, "outside the drum"},
    {"coincident", "s,1,3,0,10,0,0,0,0,0,0\nb,2,0,0,5,0,0,0,0,0,0\ns,1,3.04,0,10,0,0,0,0,0,0\n", 3,
     "coincides with the one on line 1"},
};
#define NBAD_CSV ((int)(sizeof bad_csv / sizeof bad_csv[0]))

static void check_csv_bad(void)
{
    for (int c = 0; c < NBAD_CSV; c++) {
        const csv_case *b = &bad_csv[c];
        char name[32];
        snprintf(name, sizeof name, "badcsv%02d", c);
        tb_scene sc;
        tb_error err = {""};
        if (csv_scene(&sc, name, b->csv, &err)) { CHECK(0, "%s: scene: %s", b->what, err.msg); continue; }
        tb_sim s;
        memset(&s, 0, sizeof s);
        int rc = tb_fill(&s, &sc, &err);
        char where[TB_PATH_MAX + 32];
        snprintf(where, sizeof where, "%s:%d: ", sc.particles_csv, b->line);
        CHECK(rc == TB_EINVAL, "%s: rc %d", b->what, rc);
        CHECK(!strncmp(err.msg, where, strlen(where)) && strstr(err.msg, b->word),
              "%s: message \"%s\", expected \"%s...%s\"", b->what, err.msg, where, b->word);
        CHECK(s.n == 0 && s.pos == NULL, "%s: the state was written to", b->what);
        if (rc == TB_OK) tb_sim_free(&s);
    }
    /* just touching is fine: 5% of the mean diameter apart */
    tb_scene sc;
    tb_error err = {""};
    tb_sim s;
    int rc = csv_scene(&sc, "apart", "s,1,3,0,10,0,0,0,0,0,0\ns,1,3.06,0,10,0,0,0,0,0,0\n", &err);
    if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_OK, "close but apart refused: %s", err.msg);
    if (rc == TB_OK) tb_sim_free(&s);
    /* pressed 0.35 d into the wall and each plate, as a settled bed's
     * bottom layer can be (0.24 d in run A's cross-section): contacts */
    rc = csv_scene(&sc, "pressed", "s,1,0,7.85,10,0,0,0,0,0,0\ns,1,3,0,0.15,0,0,0,0,0,0\n"
                   "s,1,-3,0,23.85,0,0,0,0,0,0\n", &err);
    if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_OK, "a particle pressed 0.35 d into a boundary refused: %s", err.msg);
    if (rc == TB_OK) tb_sim_free(&s);

    /* empty files: an empty drum */
    const char *empty[] = {"", "species,d,x,y,z,vx,vy,vz,wx,wy,wz\n# nothing\n\n"};
    for (int k = 0; k < 2; k++) {
        rc = csv_scene(&sc, "empty", empty[k], &err);
        if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
        CHECK(rc == TB_EINVAL && strstr(err.msg, "empty drum") && strstr(err.msg, sc.particles_csv),
              "empty CSV %d: %s", k, err.msg);
    }
    /* a file that is not there */
    rc = paper_scene(&sc, "nofile", 24, 16, "particles = missing.csv", &err);
    if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_EIO && strstr(err.msg, "missing.csv"), "missing CSV: %s", err.msg);

    /* not a regular file: a device or a folder, refused before any reading
     * (/dev/zero was read as one endless line until memory ran out: that one
     * is in test_step_bounds.sh, under a memory cap) */
    const char *special[] = {"/dev/null", "/"};
    for (int k = 0; k < 2; k++) {
        char fill[64];
        snprintf(fill, sizeof fill, "particles = %s", special[k]);
        rc = paper_scene(&sc, "special", 24, 16, fill, &err);
        memset(&s, 0, sizeof s);
        if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
        CHECK(rc == TB_EINVAL && strstr(err.msg, special[k]) && strstr(err.msg, "not a regular file"),
              "%s: rc %d, %s", special[k], rc, err.msg);
        CHECK(s.n == 0 && s.pos == NULL, "%s: the state was written to", special[k]);
    }

    /* a line beyond 4096 bytes, named by its line; one of 4096 is read */
    static char text[3 * 8192];
    for (int len = 4096; len <= 4097; len++) {
        char *t = text;
        t += sprintf(t, "s,1,3,0,10,0,0,0,0,0,0\n#");
        memset(t, 'x', (size_t)len - 1);
        t += len - 1;
        sprintf(t, "\ns,1,-3,0,10,0,0,0,0,0,0\n");
        rc = csv_scene(&sc, "longline", text, &err);
        memset(&s, 0, sizeof s);
        if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
        if (len == 4096) {
            CHECK(rc == TB_OK && s.n == 2, "a 4096-byte line: rc %d, %s", rc, err.msg);
        } else {
            char where[TB_PATH_MAX + 32];
            snprintf(where, sizeof where, "%s:2: line longer than 4096 bytes", sc.particles_csv);
            CHECK(rc == TB_EINVAL && strstr(err.msg, where), "a 4097-byte line: rc %d, %s", rc, err.msg);
        }
        if (rc == TB_OK) tb_sim_free(&s);
    }
    /* a NUL byte inside a row (it used to cut the row short unseen) */
    char path[512];
    snprintf(path, sizeof path, "%s/nul.csv", tmpdir);
    FILE *f = fopen(path, "wb");
    static const char nul_row[] = "s,1,3,0,10,0,0,0,0,0,0\ns,1,-3,0,10\0,0,0,0,0,0,0\n";
    fwrite(nul_row, 1, sizeof nul_row - 1, f);
    fclose(f);
    rc = paper_scene(&sc, "nul", 24, 16, "particles = nul.csv", &err);
    if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
    CHECK(rc == TB_EINVAL && strstr(err.msg, "nul.csv:2: NUL byte"), "NUL byte: rc %d, %s", rc, err.msg);
    if (rc == TB_OK) tb_sim_free(&s);
}

/* The shipped scenes give the N that MODEL.md records. */
static void check_shipped(const char *src)
{
    if (!src) {
        printf("note: neither argv[1] nor SRC names the source tree; runs/*.scene are not filled\n");
        return;
    }
    const struct { const char *name; int64_t n; } runs[] = {
        {"A", 31408}, {"C", 47520}, {"binary", 31408}, {"demo", 660}};
    for (size_t k = 0; k < sizeof runs / sizeof runs[0]; k++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/runs/%s.scene", src, runs[k].name);
        tb_scene sc;
        tb_error err = {""};
        tb_sim s;
        int rc = tb_scene_load(path, &sc, &err);
        if (rc == TB_OK) rc = tb_fill(&s, &sc, &err);
        CHECK(rc == TB_OK, "%s", err.msg);
        if (rc) continue;
        CHECK(s.n == runs[k].n, "%s: N = %lld, expected %lld", path, (long long)s.n, (long long)runs[k].n);
        tb_sim_free(&s);
    }
}

/* The source tree (for runs/): argv[1], else the environment's SRC. */
int main(int argc, char **argv)
{
    const char *src = argc > 1 ? argv[1] : getenv("SRC");
    const char *base_tmp = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/tb_fill_XXXXXX", base_tmp && *base_tmp ? base_tmp : "/tmp");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }
    check_rng();
    check_lattice("C", 120, 40, 0.4, 47520);   /* the paper's N exactly */
    check_lattice("A", 240, 30, 0.25, 31408);  /* the paper: 29704 */
    check_small_lattice();
    check_csv_good();
    check_csv_round_trip();
    check_csv_bad();
    check_shipped(src);
    DIR *d = opendir(tmpdir);
    for (struct dirent *e; d && (e = readdir(d)); ) {
        if (e->d_name[0] == '.') continue;
        char p[600];
        snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
        unlink(p);
    }
    if (d) closedir(d);
    rmdir(tmpdir);
    return check_report("test_fill");
}
