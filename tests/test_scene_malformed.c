/* Scene files: every malformed case is refused with a message naming the
 * file, the line and the key; a valid scene loads with the documented
 * defaults; every shipped scene in runs/ loads (needs SRC, the source tree). */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "scene.h"

static char tmpdir[256];

/* The base scene; the line numbers in the table below refer to it. */
static const char *const base[] = {
    "# a test scene",          /* 1 */
    "[drum]",                  /* 2 */
    "length = 20",             /* 3 */
    "diameter = 10",           /* 4 */
    "omega = 0.2",             /* 5 */
    "gravity = 5",             /* 6 */
    "wall = rough",            /* 7 */
    "end_plates = smooth",     /* 8 */
    "[contact]",               /* 9 */
    "kn = 1000",               /* 10 */
    "gamma_n = 5",             /* 11 */
    "kg = 500",                /* 12 */
    "[species b]",             /* 13 */
    "diameter = 2",            /* 14 */
    "spread = 0.2",            /* 15 */
    "gamma_s = 10",            /* 16 */
    "mu = 0.5",                /* 17 */
    "volume_share = 1",        /* 18 */
    "[species s]",             /* 19 */
    "diameter = 1",            /* 20 */
    "gamma_s = 2",             /* 21 */
    "mu = 0.1",                /* 22 */
    "volume_share = 3",        /* 23 */
    "[pair b s]",              /* 24 */
    "mu = 0.05",               /* 25 */
    "[fill]",                  /* 26 */
    "lattice_density = 0.25",  /* 27 */
    "seed = 7",                /* 28 */
    "[run]",                   /* 29 */
    "dt = auto",               /* 30 */
    "revolutions = 3",         /* 31 */
};
#define NBASE ((int)(sizeof base / sizeof base[0]))

/* One malformed scene: base lines from..to (1-based) replaced by text
 * (several lines separated by \n, or "" to delete them). The message must
 * contain "path:line:" (line 0: no line, only the path), and each of the
 * words given. */
typedef struct bad_case {
    const char *what;
    int from, to;
    const char *text;
    int line;
    const char *word[3];
} bad_case;

static const bad_case bad[] = {
    {"unknown section", 24, 24, "[paire b s]", 24, {"[paire b s]", "unknown section"}},
    {"unknown section before keys", 29, 29, "[runs]", 29, {"[runs]", "unknown section"}},
    {"empty unknown section", 31, 31, "revolutions = 3\n[outputs]", 32, {"[outputs]", "unknown section"}},
    {"unknown key", 7, 7, "colour = red", 7, {"[drum] colour", "unknown key"}},
    {"unknown key in species", 18, 18, "density = 2", 18, {"[species b] density", "unknown key"}},
    {"duplicate key", 5, 5, "omega = 0.2\nlength = 30", 6, {"[drum] length", "duplicate key", "line 3"}},
    {"missing value", 3, 3, "length =", 3, {"[drum] length", "missing value"}},
    {"missing value (species)", 17, 17, "mu =   ", 17, {"[species b] mu", "missing value"}},
    {"not a number", 3, 3, "length = abc", 3, {"[drum] length", "number expected"}},
    {"trailing garbage", 3, 3, "length = 20x", 3, {"[drum] length", "number expected", "20x"}},
    {"two numbers", 4, 4, "diameter = 10 12", 4, {"[drum] diameter", "number expected"}},
    {"nan", 11, 11, "gamma_n = nan", 11, {"[contact] gamma_n", "finite"}},
    {"inf", 10, 10, "kn = inf", 10, {"[contact] kn", "finite"}},
    {"overflow", 10, 10, "kn = 1e999", 10, {"[contact] kn", "out of range"}},
    {"negative seed", 28, 28, "seed = -1", 28, {"[fill] seed", "integer expected"}},
    {"fractional seed", 28, 28, "seed = 1.5", 28, {"[fill] seed", "integer expected"}},
    {"huge seed", 28, 28, "seed = 18446744073709551616", 28, {"[fill] seed", "out of range"}},
    {"fractional revolutions", 31, 31, "revolutions = 2.5", 31, {"[run] revolutions", "integer expected"}},
    {"negative revolutions", 31, 31, "revolutions = -1", 31, {"[run] revolutions", "integer expected"}},
    {"dt word", 30, 30, "dt = fast", 30, {"[run] dt", "auto or a number"}},
    {"dt zero", 30, 30, "dt = 0", 30, {"[run] dt", "must be > 0"}},
    {"dt negative", 30, 30, "dt = -0.001", 30, {"[run] dt", "must be > 0"}},
    {"wall word", 7, 7, "wall = bumpy", 7, {"[drum] wall", "rough or smooth"}},
    {"end_plates word", 8, 8, "end_plates = Rough", 8, {"[drum] end_plates", "rough or smooth"}},
    {"negative diameter", 14, 14, "diameter = -1", 14, {"[species b] diameter: must be > 0, got -1"}},
    {"zero diameter", 20, 20, "diameter = 0", 20, {"[species s] diameter", "must be > 0"}},
    {"negative spread", 15, 15, "spread = -0.1", 15, {"[species b] spread", "must be >= 0"}},
    {"spread = diameter", 15, 15, "spread = 2", 15, {"[species b] spread", "must be < diameter"}},
    {"default spread >= diameter", 20, 20, "diameter = 0.2", 20, {"[species s] diameter", "spread"}},
    {"zero volume share", 18, 18, "volume_share = 0", 18, {"[species b] volume_share", "must be > 0"}},
    {"negative kn", 10, 10, "kn = -1", 10, {"[contact] kn", "must be > 0"}},
    {"zero kn", 10, 10, "kn = 0", 10, {"[contact] kn", "must be > 0"}},
    {"negative gamma_n", 11, 11, "gamma_n = -5", 11, {"[contact] gamma_n", "must be >= 0"}},
    {"negative kg", 12, 12, "kg = -1", 12, {"[contact] kg", "must be >= 0"}},
    {"zero history_reset", 12, 12, "kg = 500\nhistory_reset = 0", 13, {"[contact] history_reset", "> 0"}},
    {"unknown friction_cap", 12, 12, "kg = 500\nfriction_cap = both", 13, {"[contact] friction_cap", "each or sum"}},
    {"negative gamma_s", 16, 16, "gamma_s = -10", 16, {"[species b] gamma_s", "must be >= 0"}},
    {"negative mu", 22, 22, "mu = -0.1", 22, {"[species s] mu", "must be >= 0"}},
    {"negative pair mu", 25, 25, "mu = -0.05", 25, {"[pair b s] mu", "must be >= 0"}},
    {"negative gravity", 6, 6, "gravity = -5", 6, {"[drum] gravity", "must be >= 0"}},
    {"negative omega", 5, 5, "omega = -0.2", 5, {"[drum] omega", "must be >= 0"}},
    {"zero length", 3, 3, "length = 0", 3, {"[drum] length", "must be > 0"}},
    {"negative drum diameter", 4, 4, "diameter = -10", 4, {"[drum] diameter", "must be > 0"}},
    {"negative lattice_density", 27, 27, "lattice_density = -0.25", 27, {"[fill] lattice_density", "> 0"}},
    {"negative initial_speed", 28, 28, "seed = 7\ninitial_speed = -1", 29, {"[fill] initial_speed", ">= 0"}},
    {"negative grow_time", 28, 28, "seed = 7\ngrow_time = -1", 29, {"[fill] grow_time", ">= 0"}},
    {"no species", 13, 25, "", 0, {"[species NAME]"}},
    {"duplicate species", 19, 19, "[species b]", 19, {"[species b]", "duplicate species", "line 13"}},
    {"bad species name", 13, 13, "[species b-1]", 13, {"[species b-1]", "b-1"}},
    {"species without name", 13, 13, "[species]", 13, {"[species]", "[species NAME]"}},
    {"pair with unknown species", 24, 24, "[pair b q]", 24, {"[pair b q]", "unknown species q"}},
    {"pair of one species", 24, 24, "[pair b b]", 24, {"[pair b b]", "unlike"}},
    {"duplicate pair", 25, 25, "mu = 0.05\n[pair s b]", 26, {"[pair s b]", "duplicate pair", "line 24"}},
    {"pair with one name", 24, 24, "[pair b]", 24, {"[pair b]", "[pair A B]"}},
    {"duplicate section", 9, 9, "[drum]", 9, {"[drum]", "duplicate section"}},
    {"missing omega", 5, 5, "", 2, {"[drum] omega", "missing"}},
    {"missing length", 3, 3, "", 2, {"[drum] length", "missing"}},
    {"missing gravity", 6, 6, "", 2, {"[drum] gravity", "missing"}},
    {"missing kn", 10, 10, "", 9, {"[contact] kn", "missing"}},
    {"missing kg", 12, 12, "", 9, {"[contact] kg", "missing"}},
    {"missing species gamma_s", 16, 16, "", 13, {"[species b] gamma_s", "missing"}},
    {"missing species diameter", 20, 20, "", 19, {"[species s] diameter", "missing"}},
    {"missing dt", 30, 30, "", 29, {"[run] dt", "missing"}},
    {"missing revolutions", 31, 31, "", 29, {"[run] revolutions", "missing"}},
    {"missing seed", 28, 28, "", 26, {"[fill] seed", "missing"}},
    {"no fill form", 27, 27, "", 26, {"[fill]", "lattice_density", "particles"}},
    {"both fill forms", 28, 28, "seed = 7\nparticles = p.csv", 29, {"[fill] particles", "not both"}},
    {"initial_speed with CSV", 27, 28, "particles = p.csv\ninitial_speed = 1", 28, {"[fill] initial_speed", "lattice_density"}},
    {"missing [drum]", 2, 8, "", 0, {"[drum]", "missing section"}},
    {"missing [contact]", 9, 12, "", 0, {"[contact]", "missing section"}},
    {"missing [fill]", 26, 28, "", 0, {"[fill]", "missing section"}},
    {"missing [run]", 29, 31, "", 0, {"[run]", "missing section"}},
    {"no equals sign", 3, 3, "length 20", 3, {"key = value"}},
    {"header without ]", 2, 2, "[drum", 2, {"]"}},
    {"text after header", 2, 2, "[drum] x", 2, {"after the section header"}},
    {"key before any section", 1, 1, "length = 20", 1, {"length", "outside any section"}},
    /* [output]: line 32 is its header, its keys from line 33 */
    {"output unknown key", 31, 31, "revolutions = 3\n[output]\nframes = 2", 33, {"[output] frames", "unknown key"}},
    {"output negative count", 31, 31, "revolutions = 3\n[output]\nprofile_every = -1", 33, {"[output] profile_every", "integer expected"}},
    {"output fractional count", 31, 31, "revolutions = 3\n[output]\nframe_every = 2.5", 33, {"[output] frame_every", "integer expected"}},
    {"output fractional steps", 31, 31, "revolutions = 3\n[output]\nframe_every_steps = 1e3", 33, {"[output] frame_every_steps", "integer expected"}},
    {"output zero slice_width", 31, 31, "revolutions = 3\n[output]\nslice_width = 0", 33, {"[output] slice_width", "must be > 0"}},
    {"output negative slice_width", 31, 31, "revolutions = 3\n[output]\nslice_width = -1", 33, {"[output] slice_width", "must be > 0"}},
    {"output nan slice_width", 31, 31, "revolutions = 3\n[output]\nslice_width = nan", 33, {"[output] slice_width", "finite"}},
    {"output too many slices", 31, 31, "revolutions = 3\n[output]\nslice_width = 1e-6", 33, {"[output] slice_width", "more than 1000000 slices"}},
    {"output velocities word", 31, 31, "revolutions = 3\n[output]\nframe_velocities = true", 33, {"[output] frame_velocities", "yes or no"}},
    {"output compression word", 31, 31, "revolutions = 3\n[output]\ncompression = gzip", 33, {"[output] compression", "zstd or deflate expected", "\"gzip\""}},
    {"output compression case", 31, 31, "revolutions = 3\n[output]\ncompression = Deflate", 33, {"[output] compression", "zstd or deflate expected"}},
    {"output missing value", 31, 31, "revolutions = 3\n[output]\nslice_width =", 33, {"[output] slice_width", "missing value"}},
    {"output duplicate key", 31, 31, "revolutions = 3\n[output]\nprofile_every = 1\nprofile_every = 2", 34, {"[output] profile_every", "duplicate key", "line 33"}},
    {"output duplicate section", 31, 31, "revolutions = 3\n[output]\n[output]", 33, {"[output]", "duplicate section", "line 32"}},
    {"output dense incomplete", 31, 31, "revolutions = 3\n[output]\nframe_dense_from = 30\nframe_dense_to = 40", 32, {"[output] frame_dense_every", "go together"}},
    {"output dense reversed", 31, 31, "revolutions = 3\n[output]\nframe_dense_from = 40\nframe_dense_to = 30\nframe_dense_every = 1", 34, {"[output] frame_dense_to", "must be >= frame_dense_from"}},
    {"output dense every 0", 31, 31, "revolutions = 3\n[output]\nframe_dense_from = 30\nframe_dense_to = 40\nframe_dense_every = 0", 35, {"[output] frame_dense_every", "must be >= 1"}},
    {"output dense from 0", 31, 31, "revolutions = 3\n[output]\nframe_dense_from = 0\nframe_dense_to = 40\nframe_dense_every = 1", 33, {"[output] frame_dense_from", "must be >= 1"}},
    /* runs that cannot be: step counts beyond 2^53, particles beyond the
     * drum or without finite mass, a grid or a lattice beyond memory */
    {"a revolution beyond 2^53 steps", 5, 5, "omega = 1e-300", 5, {"[drum] omega", "more than the largest step"}},
    {"a revolution shorter than a step", 5, 5, "omega = 1e6", 5, {"[drum] omega", "shorter than one step"}},
    {"dt = auto from a tiny species", 20, 20, "diameter = 1e-9\nspread = 0", 5, {"[drum] omega", "(auto)", "more than the largest step"}},
    {"target beyond 2^53 steps", 31, 31, "revolutions = 10000000000000000", 31, {"[run] revolutions", "beyond the largest step"}},
    {"settling beyond 2^53 steps", 28, 28, "seed = 7\ngrow_time = 1e300", 29, {"[fill] grow_time", "more than the largest step"}},
    {"huge species diameter", 14, 14, "diameter = 1e103", 14, {"[species b] diameter", "must be within"}},
    {"tiny species diameter", 20, 20, "diameter = 1e-60", 20, {"[species s] diameter", "must be within"}},
    {"species wider than the drum", 14, 14, "diameter = 10.5", 14, {"[species b] diameter", "wider than the drum"}},
    {"grid beyond 2^28 cells", 4, 4, "diameter = 1e5", 4, {"[drum] diameter", "neighbour grid", "2^28"}},
    {"lattice beyond memory or ids", 27, 27, "lattice_density = 1e12", 27, {"[fill] lattice_density", "particles, more than"}},
    {"line too long", 3, 3, "length = 20.000000000000000000000000000000000000000000000000000000000000000000"
     "00000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
     "00000000000000000000000000000000000000000000000000000000000000000000", 3, {"longer than"}},
};
#define NBAD ((int)(sizeof bad / sizeof bad[0]))

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) { perror(path); exit(2); }
    fputs(text, f);
    fclose(f);
}

/* The base with lines from..to replaced by text (from = 0: the base). */
static void write_case(const char *path, int from, int to, const char *text)
{
    char buf[8192] = "";
    for (int k = 1; k <= NBASE; k++) {
        if (k == from && *text) { strcat(buf, text); strcat(buf, "\n"); }
        if (k >= from && k <= to) continue;
        strcat(buf, base[k - 1]);
        strcat(buf, "\n");
    }
    write_text(path, buf);
}

static void check_bad_cases(void)
{
    char path[512];
    for (int c = 0; c < NBAD; c++) {
        const bad_case *b = &bad[c];
        snprintf(path, sizeof path, "%s/bad%02d.scene", tmpdir, c);
        write_case(path, b->from, b->to, b->text);
        tb_scene sc;
        memset(&sc, 0x5a, sizeof sc);
        tb_error err = {""};
        int rc = tb_scene_load(path, &sc, &err);
        CHECK(rc == TB_EINVAL, "%s: rc = %d, message \"%s\"", b->what, rc, err.msg);
        char where[600];
        if (b->line) snprintf(where, sizeof where, "%s:%d: ", path, b->line);
        else snprintf(where, sizeof where, "%s: ", path);
        CHECK(strncmp(err.msg, where, strlen(where)) == 0, "%s: message \"%s\" should start with \"%s\"",
              b->what, err.msg, where);
        for (int w = 0; w < 3 && b->word[w]; w++)
            CHECK(strstr(err.msg, b->word[w]) != NULL, "%s: message \"%s\" lacks \"%s\"",
                  b->what, err.msg, b->word[w]);
        /* on failure nothing is kept */
        unsigned char *p = (unsigned char *)&sc;
        size_t untouched = 0;
        for (size_t k = 0; k < sizeof sc; k++) untouched += p[k] == 0x5a;
        CHECK(untouched == sizeof sc, "%s: the scene was written to on failure", b->what);
    }
}

/* Too many species: the ninth is refused at its header. */
static void check_too_many_species(void)
{
    char text[2048] = "volume_share = 3";
    for (int k = 1; k <= 7; k++) {
        char one[128];
        snprintf(one, sizeof one, "\n[species c%d]\ndiameter = 1\ngamma_s = 1\nmu = 0.1", k);
        strcat(text, one);
    }
    char path[512];
    snprintf(path, sizeof path, "%s/nine.scene", tmpdir);
    write_case(path, 23, 23, text);
    tb_scene sc;
    tb_error err = {""};
    CHECK(tb_scene_load(path, &sc, &err) == TB_EINVAL, "nine species accepted");
    char where[600];
    snprintf(where, sizeof where, "%s:%d: [species c7]", path, 23 + 1 + 6 * 4);
    CHECK(strstr(err.msg, where) && strstr(err.msg, "more than 8"), "message \"%s\", expected \"%s\"",
          err.msg, where);

    /* eight are fine */
    char *last = strstr(text, "\n[species c7]");
    *last = '\0';
    write_case(path, 23, 23, text);
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "eight species refused: %s", err.msg);
    CHECK(sc.nspecies == 8, "nspecies = %d", sc.nspecies);
}

static void check_valid(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/good.scene", tmpdir);
    write_case(path, 0, 0, "");
    tb_scene sc;
    tb_error err = {""};
    int rc = tb_scene_load(path, &sc, &err);
    CHECK(rc == TB_OK, "the base scene is refused: %s", err.msg);
    if (rc) return;
    CHECK(!strcmp(sc.path, path), "path %s", sc.path);
    CHECK(sc.length == 20 && sc.diameter == 10 && sc.omega == 0.2 && sc.gravity == 5, "drum");
    CHECK(sc.wall_rough == 1 && sc.end_plates_rough == 0, "wall %d, plates %d", sc.wall_rough,
          sc.end_plates_rough);
    CHECK(sc.kn == 1000 && sc.gamma_n == 5 && sc.kg == 500, "contact");
    CHECK(sc.history_reset == 0.1, "history_reset default %g", sc.history_reset);
    CHECK(sc.friction_cap_sum == 0, "friction_cap default: each (MODEL.md)");
    CHECK(sc.nspecies == 2, "nspecies %d", sc.nspecies);
    CHECK(!strcmp(sc.species[0].name, "b") && !strcmp(sc.species[1].name, "s"), "species order");
    CHECK(tb_scene_species_index(&sc, "s") == 1 && tb_scene_species_index(&sc, "m") == -1, "index");
    CHECK(sc.species[0].diameter == 2 && sc.species[1].diameter == 1, "diameters");
    CHECK(sc.species[1].spread == 0.2, "spread default %g", sc.species[1].spread);
    CHECK_ABS(sc.species[0].volume_share, 0.25, 1e-15);
    CHECK_ABS(sc.species[1].volume_share, 0.75, 1e-15);
    /* diagonal: own values; unlike: the lower gamma_s, mu overridden by [pair] */
    CHECK(sc.gamma_s_pair[0][0] == 10 && sc.gamma_s_pair[1][1] == 2, "gamma_s diagonal");
    CHECK(sc.mu_pair[0][0] == 0.5 && sc.mu_pair[1][1] == 0.1, "mu diagonal");
    CHECK(sc.gamma_s_pair[0][1] == 2 && sc.gamma_s_pair[1][0] == 2, "gamma_s unlike = lower");
    CHECK(sc.mu_pair[0][1] == 0.05 && sc.mu_pair[1][0] == 0.05, "mu unlike = [pair]");
    CHECK(sc.lattice_density == 0.25 && sc.seed == 7, "fill");
    CHECK(sc.initial_speed == 0.5 && sc.grow_time == 2.0, "fill defaults %g %g", sc.initial_speed,
          sc.grow_time);
    CHECK(sc.particles_csv[0] == '\0', "particles_csv %s", sc.particles_csv);
    CHECK(sc.dt_auto == 1, "dt_auto");
    CHECK(sc.dt == tb_scene_auto_dt(&sc) && sc.dt > 0, "dt %g", sc.dt);
    CHECK(sc.revolutions == 3, "revolutions");

    /* the time scales, by hand: d = 0.8, m = 0.512, m_eff = 0.256 */
    double m_eff = 0.256, beta = 5 / (2 * m_eff);
    double tc = M_PI / sqrt(1000 / m_eff - beta * beta);
    CHECK_REL(tb_scene_contact_time(&sc), tc, 1e-12);
    CHECK_REL(tb_scene_auto_dt(&sc), tc / 30, 1e-12);
    tb_scene hard = sc;
    hard.kg = 1e6;   /* the transverse bound for 12 contacts takes over (test_stability.c;
                        the predicted damping velocity doubles the damping in it) */
    double wt2 = 12 * 7 * 1e6 / 0.512, bt = 12 * 7 * 2 / (2 * 0.512);
    CHECK(hard.damping_predicted == 1, "damping_velocity defaults to predicted");
    CHECK_REL(tb_scene_auto_dt(&hard), 2 / (2 * bt + sqrt(4 * bt * bt + wt2)), 1e-12);
    hard = sc;
    hard.gamma_n = 100;   /* overdamped: the undamped time scale */
    CHECK_REL(tb_scene_contact_time(&hard), M_PI * sqrt(m_eff / 1000), 1e-12);

    /* the hash: 32 lowercase hex; blind to revolutions, the CSV path and
     * the file's path; sees the physics */
    char h0[33], h1[33];
    tb_scene_physics_hash(&sc, h0);
    CHECK(strlen(h0) == 32 && strspn(h0, "0123456789abcdef") == 32, "hash %s", h0);
    tb_scene t = sc;
    t.revolutions = 99;
    strcpy(t.path, "elsewhere.scene");
    tb_scene_physics_hash(&t, h1);
    CHECK(!strcmp(h0, h1), "hash changed with revolutions/path");
    double *fields[] = {&t.length, &t.diameter, &t.omega, &t.gravity, &t.kn, &t.gamma_n, &t.kg,
                        &t.history_reset, &t.species[1].mu, &t.species[0].spread,
                        &t.species[1].volume_share, &t.gamma_s_pair[0][1], &t.mu_pair[1][0],
                        &t.lattice_density, &t.initial_speed, &t.grow_time, &t.dt};
    for (size_t k = 0; k < sizeof fields / sizeof fields[0]; k++) {
        t = sc;
        *fields[k] = *fields[k] * 1.5 + 0.001;   /* the pointers are into t */
        tb_scene_physics_hash(&t, h1);
        CHECK(strcmp(h0, h1) != 0, "hash blind to field %zu", k);
    }
    t = sc; t.seed = 8; tb_scene_physics_hash(&t, h1);
    CHECK(strcmp(h0, h1) != 0, "hash blind to seed");
    t = sc; t.wall_rough = 0; tb_scene_physics_hash(&t, h1);
    CHECK(strcmp(h0, h1) != 0, "hash blind to wall");
    t = sc; t.friction_cap_sum = 1; tb_scene_physics_hash(&t, h1);
    CHECK(strcmp(h0, h1) != 0, "hash blind to friction_cap");
    t = sc; strcpy(t.species[1].name, "x"); tb_scene_physics_hash(&t, h1);
    CHECK(strcmp(h0, h1) != 0, "hash blind to species names");

    /* without [pair], mu is the lower one too; explicit dt; comments,
     * indentation and blank lines */
    write_case(path, 24, 25, "");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    CHECK(sc.mu_pair[0][1] == 0.1 && sc.mu_pair[1][0] == 0.1, "mu unlike = lower");
    write_case(path, 30, 31, "  dt = 0.001   ; a comment\n\n  # another\nrevolutions = 0");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    CHECK(sc.dt == 0.001 && sc.dt_auto == 0 && sc.revolutions == 0, "dt %g auto %d", sc.dt, sc.dt_auto);
    /* only gamma_s overridden */
    write_case(path, 25, 25, "gamma_s = 7");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    CHECK(sc.gamma_s_pair[1][0] == 7 && sc.mu_pair[1][0] == 0.1, "gamma_s override");
    /* the other cap reading (sensitivity runs) */
    write_case(path, 12, 12, "kg = 500\nfriction_cap = sum");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    CHECK(sc.friction_cap_sum == 1, "friction_cap = sum read as %d", sc.friction_cap_sum);

    /* CSV form: the path is resolved against the scene's folder */
    write_case(path, 27, 28, "particles = p.csv");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    char want[600];
    snprintf(want, sizeof want, "%s/p.csv", tmpdir);
    CHECK(!strcmp(sc.particles_csv, want), "particles_csv %s, expected %s", sc.particles_csv, want);
    CHECK(sc.seed == 0 && sc.lattice_density == 0, "CSV seed default %llu", (unsigned long long)sc.seed);
    write_case(path, 27, 28, "particles = /abs/p.csv\nseed = 3");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    CHECK(!strcmp(sc.particles_csv, "/abs/p.csv") && sc.seed == 3, "absolute %s", sc.particles_csv);

    /* a file that is not there */
    snprintf(path, sizeof path, "%s/none.scene", tmpdir);
    CHECK(tb_scene_load(path, &sc, &err) == TB_EIO && strstr(err.msg, path), "%s", err.msg);
}

/* [output]: defaults with and without [output], every key read, and the
 * revolution keys refused when the drum does not turn; none of it changes
 * the physics hash. */
static void check_output(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/output.scene", tmpdir);
    tb_scene sc, full;
    tb_error err = {""};
    write_case(path, 0, 0, "");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    const tb_output_spec *o = &sc.output;
    CHECK(o->profile_every == 1 && o->frame_every == 10 && o->slice_width == 1.0, "defaults %lld %lld %g",
          (long long)o->profile_every, (long long)o->frame_every, o->slice_width);
    CHECK(o->frame_velocities == 0 && o->profile_every_steps == 0 && o->frame_every_steps == 0 &&
          o->frame_dense_every == 0, "defaults off");
    CHECK(o->compression == TB_COMPRESSION_ZSTD, "default compression %d", o->compression);
    char h0[33], h1[33];
    tb_scene_physics_hash(&sc, h0);

    write_case(path, 31, 31, "revolutions = 3\n[output]\nprofile_every = 2\nslice_width = 0.5\n"
               "frame_every = 0\nframe_dense_from = 30\nframe_dense_to = 40\nframe_dense_every = 1\n"
               "frame_velocities = yes\nprofile_every_steps = 100\nframe_every_steps = 7");
    CHECK(tb_scene_load(path, &full, &err) == TB_OK, "%s", err.msg);
    o = &full.output;
    CHECK(o->profile_every == 2 && o->slice_width == 0.5 && o->frame_every == 0, "keys %lld %g %lld",
          (long long)o->profile_every, o->slice_width, (long long)o->frame_every);
    CHECK(o->frame_dense_from == 30 && o->frame_dense_to == 40 && o->frame_dense_every == 1, "dense");
    CHECK(o->frame_velocities == 1 && o->profile_every_steps == 100 && o->frame_every_steps == 7, "rest");
    tb_scene_physics_hash(&full, h1);
    CHECK(!strcmp(h0, h1), "[output] changed the physics hash");
    write_case(path, 31, 31, "revolutions = 3\n[output]\nframe_velocities = no\nslice_width = 20");
    CHECK(tb_scene_load(path, &full, &err) == TB_OK && full.output.frame_velocities == 0, "%s", err.msg);
    write_case(path, 31, 31, "revolutions = 3\n[output]\ncompression = deflate");
    CHECK(tb_scene_load(path, &full, &err) == TB_OK && full.output.compression == TB_COMPRESSION_DEFLATE,
          "%s", err.msg);
    tb_scene_physics_hash(&full, h1);
    CHECK(!strcmp(h0, h1), "[output] compression changed the physics hash");
    write_case(path, 31, 31, "revolutions = 3\n[output]\ncompression = zstd");
    CHECK(tb_scene_load(path, &full, &err) == TB_OK && full.output.compression == TB_COMPRESSION_ZSTD,
          "%s", err.msg);

    /* omega = 0: the revolution keys default to off, and are refused */
    write_case(path, 5, 5, "omega = 0");
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    CHECK(sc.output.profile_every == 0 && sc.output.frame_every == 0, "omega 0 defaults %lld %lld",
          (long long)sc.output.profile_every, (long long)sc.output.frame_every);
    char text[512];
    static const char *const revkeys[] = {"profile_every = 1", "frame_every = 5", "frame_dense_from = 1"};
    for (int k = 0; k < 3; k++) {
        snprintf(text, sizeof text, "%s\n[output]\nprofile_every_steps = 50\n%s", base[30], revkeys[k]);
        char buf[8192] = "";
        for (int line = 1; line <= NBASE; line++) {
            strcat(buf, line == 5 ? "omega = 0" : line == 31 ? text : base[line - 1]);
            strcat(buf, "\n");
        }
        write_text(path, buf);
        CHECK(tb_scene_load(path, &sc, &err) == TB_EINVAL, "omega 0 with %s accepted", revkeys[k]);
        char where[600], key[64];
        snprintf(where, sizeof where, "%s:34: [output] ", path);
        snprintf(key, sizeof key, "%.*s", (int)strcspn(revkeys[k], " "), revkeys[k]);
        CHECK(strncmp(err.msg, where, strlen(where)) == 0 && strstr(err.msg, key) &&
              strstr(err.msg, "omega = 0"), "omega 0, %s: message \"%s\"", key, err.msg);
    }
    /* but the step schedules are fine */
    snprintf(text, sizeof text, "%s\n[output]\nprofile_every_steps = 50\nframe_every_steps = 500", base[30]);
    char buf[8192] = "";
    for (int line = 1; line <= NBASE; line++) {
        strcat(buf, line == 5 ? "omega = 0" : line == 31 ? text : base[line - 1]);
        strcat(buf, "\n");
    }
    write_text(path, buf);
    CHECK(tb_scene_load(path, &sc, &err) == TB_OK, "%s", err.msg);
    CHECK(sc.output.profile_every_steps == 50 && sc.output.frame_every_steps == 500 &&
          sc.output.profile_every == 0, "omega 0 step schedules");
}

/* The paper's numbers: t_c = 0.063 and dt = t_c / 30 = 0.0021 (MODEL.md). */
static void check_shipped(const char *src)
{
    if (!src) {
        printf("note: neither argv[1] nor SRC names the source tree; the shipped scenes in runs/ are not checked\n");
        return;
    }
    char dirname[4096];
    snprintf(dirname, sizeof dirname, "%s/runs", src);
    DIR *d = opendir(dirname);
    CHECK(d != NULL, "cannot open %s", dirname);
    if (!d) return;
    int seen = 0;
    for (struct dirent *e; (e = readdir(d)); ) {
        size_t n = strlen(e->d_name);
        if (n < 7 || strcmp(e->d_name + n - 6, ".scene")) continue;
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dirname, e->d_name);
        tb_scene sc;
        tb_error err = {""};
        int rc = tb_scene_load(path, &sc, &err);
        CHECK(rc == TB_OK, "%s", err.msg);
        seen++;
        if (rc == TB_OK && !strcmp(e->d_name, "C.scene")) {
            CHECK(sc.nspecies == 3 && sc.lattice_density == 0.4, "C.scene");
            CHECK_ABS(tb_scene_contact_time(&sc), 0.0627, 0.0001);
            CHECK_ABS(sc.dt, 0.00209, 0.00001);
        }
    }
    closedir(d);
    CHECK(seen >= 5, "only %d scenes in %s", seen, dirname);
}

/* The source tree (for runs/): argv[1], else the environment's SRC. */
int main(int argc, char **argv)
{
    const char *src = argc > 1 ? argv[1] : getenv("SRC");
    const char *base_tmp = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/tb_scene_XXXXXX", base_tmp && *base_tmp ? base_tmp : "/tmp");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }
    check_bad_cases();
    check_too_many_species();
    check_valid();
    check_output();
    check_shipped(src);
    /* tidy up: our own files only */
    DIR *d = opendir(tmpdir);
    for (struct dirent *e; d && (e = readdir(d)); ) {
        if (e->d_name[0] == '.') continue;
        char p[600];
        snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
        unlink(p);
    }
    if (d) closedir(d);
    rmdir(tmpdir);
    return check_report("test_scene_malformed");
}
