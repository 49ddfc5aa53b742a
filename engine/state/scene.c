/* Scene files: INI (libinih) -> a validated tb_scene. The format and every
 * key are documented in docs/scene.md; the key tables below are the single
 * place that says which keys exist, their types, bounds and defaults.
 *
 * libinih gives the handler no line numbers, so we feed it lines through our
 * own reader, which counts them and also sees every section header (inih
 * reports a section only when a key follows, and never an empty one). */
#include "scene.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <ini.h>
#include <xxhash.h>

#include "stability.h"

/* ---- the key tables ---------------------------------------------------- */

enum kind { SEC_DRUM, SEC_CONTACT, SEC_SPECIES, SEC_PAIR, SEC_FILL, SEC_RUN, SEC_OUTPUT };

enum vtype {
    V_NUM,     /* a finite double */
    V_UINT64,  /* an unsigned 64-bit integer (decimal digits only) */
    V_COUNT,   /* a non-negative int64 (decimal digits only) */
    V_WORD,    /* rough | smooth, stored as 1 | 0 */
    V_PATH,    /* a file name */
    V_DT,      /* auto | a number > 0 */
    V_BOOL,    /* yes | no, stored as 1 | 0 */
    V_DAMPV,   /* predicted | half, stored as 1 | 0 */
    V_INTEGRATOR, /* verlet | arkode, stored as TB_INTEGRATOR_* */
    V_COMPRESSION, /* zstd | deflate, stored as TB_COMPRESSION_* */
    V_CAP      /* each | sum, stored as 0 | 1 */
};

enum bound { B_NONE, B_POS, B_NONNEG };

typedef struct key_spec {
    const char *name;
    enum vtype type;
    enum bound bound;
    int required;   /* must be given ([fill]'s needs depend on its form) */
    double dflt;    /* value when absent (numbers and words) */
} key_spec;

enum { DRUM_LENGTH, DRUM_DIAMETER, DRUM_OMEGA, DRUM_GRAVITY, DRUM_WALL, DRUM_END_PLATES };
static const key_spec drum_keys[] = {
    {"length", V_NUM, B_POS, 1, 0},
    {"diameter", V_NUM, B_POS, 1, 0},
    {"omega", V_NUM, B_NONNEG, 1, 0},
    {"gravity", V_NUM, B_NONNEG, 1, 0},
    {"wall", V_WORD, B_NONE, 0, 1},        /* rough (MODEL.md) */
    {"end_plates", V_WORD, B_NONE, 0, 0},  /* smooth (MODEL.md) */
    {NULL, 0, 0, 0, 0}};

enum { CONTACT_KN, CONTACT_GAMMA_N, CONTACT_KG, CONTACT_HISTORY_RESET, CONTACT_FRICTION_CAP };
static const key_spec contact_keys[] = {
    {"kn", V_NUM, B_POS, 1, 0},
    {"gamma_n", V_NUM, B_NONNEG, 1, 0},
    {"kg", V_NUM, B_NONNEG, 1, 0},
    {"history_reset", V_NUM, B_POS, 0, 0.1},
    {"friction_cap", V_CAP, B_NONE, 0, 0},   /* each (MODEL.md); sum: a sensitivity reading */
    {NULL, 0, 0, 0, 0}};

enum { SPECIES_DIAMETER, SPECIES_SPREAD, SPECIES_GAMMA_S, SPECIES_MU, SPECIES_VOLUME_SHARE };
static const key_spec species_keys[] = {
    {"diameter", V_NUM, B_POS, 1, 0},
    {"spread", V_NUM, B_NONNEG, 0, 0.2},
    {"gamma_s", V_NUM, B_NONNEG, 1, 0},
    {"mu", V_NUM, B_NONNEG, 1, 0},
    {"volume_share", V_NUM, B_POS, 0, 1.0},
    {NULL, 0, 0, 0, 0}};

enum { PAIR_GAMMA_S, PAIR_MU };
static const key_spec pair_keys[] = {
    {"gamma_s", V_NUM, B_NONNEG, 0, 0},
    {"mu", V_NUM, B_NONNEG, 0, 0},
    {NULL, 0, 0, 0, 0}};

enum { FILL_LATTICE_DENSITY, FILL_SEED, FILL_INITIAL_SPEED, FILL_GROW_TIME, FILL_PARTICLES };
static const key_spec fill_keys[] = {
    {"lattice_density", V_NUM, B_POS, 0, 0},
    {"seed", V_UINT64, B_NONE, 0, 0},
    {"initial_speed", V_NUM, B_NONNEG, 0, 0.5},
    {"grow_time", V_NUM, B_NONNEG, 0, 2.0},
    {"particles", V_PATH, B_NONE, 0, 0},
    {NULL, 0, 0, 0, 0}};

enum { RUN_DT, RUN_REVOLUTIONS, RUN_DAMPING_VELOCITY, RUN_INTEGRATOR, RUN_RTOL, RUN_ATOL };
static const key_spec run_keys[] = {
    {"dt", V_DT, B_POS, 1, 0},
    {"revolutions", V_COUNT, B_NONE, 1, 0},
    {"damping_velocity", V_DAMPV, B_NONE, 0, 1},   /* predicted (docs/accuracy.md) */
    /* ARKODE: a reference for small scenes (engine/physics/arkode.h, docs/accuracy.md) */
    {"integrator", V_INTEGRATOR, B_NONE, 0, TB_INTEGRATOR_VERLET},
    {"rtol", V_NUM, B_POS, 0, 1e-8},
    {"atol", V_NUM, B_POS, 0, 1e-11},
    {NULL, 0, 0, 0, 0}};

/* [output]: what is recorded (docs/output.md); the counts are revolutions
 * unless named _steps. The revolution defaults are resolved in build_output
 * (they are off when the drum does not turn). */
enum { OUT_PROFILE_EVERY, OUT_SLICE_WIDTH, OUT_FRAME_EVERY, OUT_DENSE_FROM, OUT_DENSE_TO,
       OUT_DENSE_EVERY, OUT_FRAME_VELOCITIES, OUT_PROFILE_EVERY_STEPS, OUT_FRAME_EVERY_STEPS,
       OUT_COMPRESSION };
static const key_spec output_keys[] = {
    {"profile_every", V_COUNT, B_NONE, 0, 0},
    {"slice_width", V_NUM, B_POS, 0, 1.0},
    {"frame_every", V_COUNT, B_NONE, 0, 0},
    {"frame_dense_from", V_COUNT, B_NONE, 0, 0},
    {"frame_dense_to", V_COUNT, B_NONE, 0, 0},
    {"frame_dense_every", V_COUNT, B_NONE, 0, 0},
    {"frame_velocities", V_BOOL, B_NONE, 0, 0},
    {"profile_every_steps", V_COUNT, B_NONE, 0, 0},
    {"frame_every_steps", V_COUNT, B_NONE, 0, 0},
    {"compression", V_COMPRESSION, B_NONE, 0, TB_COMPRESSION_ZSTD},
    {NULL, 0, 0, 0, 0}};
#define OUTPUT_PROFILE_EVERY_DEFAULT 1
#define OUTPUT_FRAME_EVERY_DEFAULT 10
#define OUTPUT_MAX_SLICES 1000000

static const key_spec *const keys_of[] = {
    [SEC_DRUM] = drum_keys, [SEC_CONTACT] = contact_keys,
    [SEC_SPECIES] = species_keys, [SEC_PAIR] = pair_keys,
    [SEC_FILL] = fill_keys, [SEC_RUN] = run_keys, [SEC_OUTPUT] = output_keys};

/* ---- parse state ------------------------------------------------------- */

#define MAX_KEYS 12
/* drum, contact, fill, run, output, 8 species, 28 unlike pairs, and a margin so that
 * a file with too many pairs is refused for what is wrong with them */
#define MAX_SECTIONS 64

typedef struct section {
    enum kind kind;
    int line;                      /* of the header */
    char label[3 * TB_NAME_MAX + 16]; /* "[species b]", for messages */
    char name[2][TB_NAME_MAX];     /* species NAME, or pair A B */
    int line_of[MAX_KEYS];         /* line where each key was given, 0: absent */
    double num[MAX_KEYS];          /* V_NUM, V_WORD (1/0), V_DT (0: auto) */
    uint64_t uint[MAX_KEYS];       /* V_UINT64, V_COUNT */
} section;

typedef struct ctx {
    const char *path;
    const char *buf;               /* the whole file */
    size_t len, pos;               /* and the reader's position in it */
    int line;                      /* the line the reader handed out last */
    section sec[MAX_SECTIONS];
    int nsec;
    section *cur;                  /* the section being read, NULL before any */
    char particles[TB_PATH_MAX];   /* [fill] particles, as written */
    int failed, err_line;          /* the first error found, and its line */
    int code;
    tb_error *err;
} ctx;

/* Records the first error: "path:line: [section] key: message" (key may be
 * NULL, line 0 means the file as a whole). Returns 0 for inih's handler. */
__attribute__((format(printf, 5, 6)))
static int fail_at(ctx *c, int line, const section *s, const char *key, const char *fmt, ...)
{
    if (c->failed) return 0;
    char what[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    char where[64] = "";
    if (line > 0) snprintf(where, sizeof where, "%d:", line);
    if (s && key)
        tb_fail(c->err, TB_EINVAL, "%s:%s %s %s: %s", c->path, where, s->label, key, what);
    else if (s)
        tb_fail(c->err, TB_EINVAL, "%s:%s %s: %s", c->path, where, s->label, what);
    else
        tb_fail(c->err, TB_EINVAL, "%s:%s %s", c->path, where, what);
    c->failed = 1;
    c->err_line = line;
    c->code = TB_EINVAL;
    return 0;
}

/* ---- section headers ---------------------------------------------------- */

static int valid_name(const char *s)
{
    if (!*s || strlen(s) >= TB_NAME_MAX) return 0;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && *s != '_') return 0;
    return 1;
}

static section *find_section(ctx *c, enum kind kind)
{
    for (int k = 0; k < c->nsec; k++)
        if (c->sec[k].kind == kind) return &c->sec[k];
    return NULL;
}

/* Opens the section named by the text between '[' and ']'. */
static void open_section(ctx *c, char *text)
{
    char *tok[4], *save = NULL;
    int ntok = 0;
    for (char *t = strtok_r(text, " \t", &save); t; t = strtok_r(NULL, " \t", &save)) {
        if (ntok == 4) break;
        tok[ntok++] = t;
    }
    c->cur = NULL;
    section tmp = {.line = c->line};
    static const struct { const char *word; enum kind kind; int ntok; const char *form; } forms[] = {
        {"drum", SEC_DRUM, 1, "[drum]"}, {"contact", SEC_CONTACT, 1, "[contact]"},
        {"species", SEC_SPECIES, 2, "[species NAME]"}, {"pair", SEC_PAIR, 3, "[pair A B]"},
        {"fill", SEC_FILL, 1, "[fill]"}, {"run", SEC_RUN, 1, "[run]"},
        {"output", SEC_OUTPUT, 1, "[output]"}};
    int f = -1;
    for (int k = 0; ntok > 0 && k < (int)(sizeof forms / sizeof forms[0]); k++)
        if (!strcmp(tok[0], forms[k].word)) f = k;
    /* the label as written, normalised to single spaces */
    size_t at = 0;
    tmp.label[at++] = '[';
    for (int k = 0; k < ntok; k++) {
        int w = snprintf(tmp.label + at, sizeof tmp.label - at, "%s%.*s", k ? " " : "",
                         TB_NAME_MAX, tok[k]);
        if (w > 0) at += (size_t)w;
        if (at >= sizeof tmp.label - 2) { at = sizeof tmp.label - 2; break; }
    }
    tmp.label[at++] = ']';
    tmp.label[at] = '\0';
    if (f < 0) {
        fail_at(c, c->line, &tmp, NULL, "unknown section (expected [drum], [contact], "
                "[species NAME], [pair A B], [fill], [run] or [output])");
        return;
    }
    if (ntok != forms[f].ntok) {
        fail_at(c, c->line, &tmp, NULL, "expected %s", forms[f].form);
        return;
    }
    tmp.kind = forms[f].kind;
    for (int k = 1; k < ntok; k++) {
        if (!valid_name(tok[k])) {
            fail_at(c, c->line, &tmp, NULL, "species name \"%s\": 1 to %d letters, digits or _ expected",
                    tok[k], TB_NAME_MAX - 1);
            return;
        }
        strcpy(tmp.name[k - 1], tok[k]);
    }
    int nspecies = 0;
    for (int k = 0; k < c->nsec; k++) {
        const section *o = &c->sec[k];
        if (o->kind != tmp.kind) continue;
        if (tmp.kind == SEC_SPECIES) {
            nspecies++;
            if (!strcmp(o->name[0], tmp.name[0]))
                { fail_at(c, c->line, &tmp, NULL, "duplicate species (first on line %d)", o->line); return; }
        } else if (tmp.kind == SEC_PAIR) {
            int same = (!strcmp(o->name[0], tmp.name[0]) && !strcmp(o->name[1], tmp.name[1]))
                    || (!strcmp(o->name[0], tmp.name[1]) && !strcmp(o->name[1], tmp.name[0]));
            if (same) { fail_at(c, c->line, &tmp, NULL, "duplicate pair (first on line %d)", o->line); return; }
        } else {
            fail_at(c, c->line, &tmp, NULL, "duplicate section (first on line %d)", o->line);
            return;
        }
    }
    if (tmp.kind == SEC_SPECIES && nspecies == TB_MAX_SPECIES) {
        fail_at(c, c->line, &tmp, NULL, "more than %d species", TB_MAX_SPECIES);
        return;
    }
    if (tmp.kind == SEC_PAIR && !strcmp(tmp.name[0], tmp.name[1])) {
        fail_at(c, c->line, &tmp, NULL, "a pair of unlike species expected (set gamma_s and mu "
                "of a species in [species %s])", tmp.name[0]);
        return;
    }
    if (c->nsec == MAX_SECTIONS) {
        fail_at(c, c->line, &tmp, NULL, "too many sections (at most %d)", MAX_SECTIONS);
        return;
    }
    const key_spec *spec = keys_of[tmp.kind];
    for (int k = 0; spec[k].name; k++) tmp.num[k] = spec[k].dflt;
    c->sec[c->nsec] = tmp;
    c->cur = &c->sec[c->nsec++];
}

/* ---- the reader: one line at a time, counted ---------------------------- */

static char *read_line(char *str, int num, void *stream)
{
    ctx *c = stream;
    if (c->failed || c->pos >= c->len) return NULL;  /* stop at the first error */
    const char *start = c->buf + c->pos;
    const char *nl = memchr(start, '\n', c->len - c->pos);
    size_t n = nl ? (size_t)(nl - start) : c->len - c->pos;
    c->pos += n + (nl ? 1 : 0);
    c->line++;
    if (c->line == 1 && n >= 3 && !memcmp(start, "\xEF\xBB\xBF", 3)) { start += 3; n -= 3; }
    if (memchr(start, '\0', n)) { fail_at(c, c->line, NULL, NULL, "NUL byte in line"); return NULL; }
    /* Leading blanks are dropped so that inih never takes an indented line
     * for the continuation of the previous value. */
    while (n > 0 && (*start == ' ' || *start == '\t')) { start++; n--; }
    while (n > 0 && (start[n - 1] == '\r' || start[n - 1] == ' ' || start[n - 1] == '\t')) n--;
    if (n + 1 > (size_t)num) {
        fail_at(c, c->line, NULL, NULL, "line longer than %d characters", num - 1);
        return NULL;
    }
    memcpy(str, start, n);
    str[n] = '\0';
    if (str[0] == '[') {
        char *close = strchr(str, ']');
        if (!close) { fail_at(c, c->line, NULL, NULL, "section header without ']'"); return NULL; }
        const char *rest = close + 1;
        while (*rest == ' ' || *rest == '\t') rest++;
        if (*rest && *rest != ';' && *rest != '#') {
            fail_at(c, c->line, NULL, NULL, "text after the section header: \"%s\"", rest);
            return NULL;
        }
        char inside[256];
        size_t m = (size_t)(close - str - 1);
        if (m >= sizeof inside) m = sizeof inside - 1;
        memcpy(inside, str + 1, m);
        inside[m] = '\0';
        open_section(c, inside);
        if (c->failed) return NULL;
    }
    return str;
}

/* ---- values --------------------------------------------------------------- */

/* strtod with full checking: the whole text, finite, in range. Returns NULL
 * or what is wrong. (The engine never calls setlocale: '.' is the point.) */
static const char *parse_number(const char *v, double *out)
{
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    if (end == v || *end != '\0') return "number expected";
    if (isnan(x) || isinf(x)) return errno == ERANGE ? "out of range" : "finite number expected";
    if (errno == ERANGE) return "out of range";
    *out = x == 0.0 ? 0.0 : x;   /* no -0: the hash sees one zero */
    return NULL;
}

static const char *parse_unsigned(const char *v, uint64_t max, uint64_t *out)
{
    for (const char *p = v; *p; p++)
        if (!isdigit((unsigned char)*p)) return "non-negative integer expected";
    errno = 0;
    char *end;
    unsigned long long x = strtoull(v, &end, 10);
    if (errno == ERANGE || x > max) return "out of range";
    *out = (uint64_t)x;
    return NULL;
}

static int handle_key(void *user, const char *sect, const char *key, const char *value)
{
    (void)sect;   /* the reader has opened the section already */
    ctx *c = user;
    if (c->failed) return 0;
    section *s = c->cur;
    if (!s) return fail_at(c, c->line, NULL, NULL, "%s: key outside any section", key);
    const key_spec *spec = keys_of[s->kind];
    int k = 0;
    while (spec[k].name && strcmp(spec[k].name, key)) k++;
    if (!spec[k].name) {
        char list[256] = "";
        for (int q = 0; spec[q].name; q++) {
            strcat(list, q ? ", " : "");
            strcat(list, spec[q].name);
        }
        return fail_at(c, c->line, s, key, "unknown key (known: %s)", list);
    }
    if (s->line_of[k])
        return fail_at(c, c->line, s, key, "duplicate key (first on line %d)", s->line_of[k]);
    if (!*value) return fail_at(c, c->line, s, key, "missing value");

    const char *bad = NULL;
    switch (spec[k].type) {
    case V_NUM:
        bad = parse_number(value, &s->num[k]);
        break;
    case V_DT:
        if (!strcmp(value, "auto")) { s->num[k] = 0.0; break; }
        bad = parse_number(value, &s->num[k]);
        if (bad) bad = "auto or a number expected";
        break;
    case V_UINT64:
        bad = parse_unsigned(value, UINT64_MAX, &s->uint[k]);
        break;
    case V_COUNT:
        bad = parse_unsigned(value, INT64_MAX, &s->uint[k]);
        break;
    case V_WORD:
        if (!strcmp(value, "rough")) s->num[k] = 1.0;
        else if (!strcmp(value, "smooth")) s->num[k] = 0.0;
        else bad = "rough or smooth expected";
        break;
    case V_BOOL:
        if (!strcmp(value, "yes")) s->num[k] = 1.0;
        else if (!strcmp(value, "no")) s->num[k] = 0.0;
        else bad = "yes or no expected";
        break;
    case V_DAMPV:
        if (!strcmp(value, "predicted")) s->num[k] = 1.0;
        else if (!strcmp(value, "half")) s->num[k] = 0.0;
        else bad = "predicted or half expected";
        break;
    case V_INTEGRATOR:
        if (!strcmp(value, "verlet")) s->num[k] = TB_INTEGRATOR_VERLET;
        else if (!strcmp(value, "arkode")) s->num[k] = TB_INTEGRATOR_ARKODE;
        else bad = "verlet or arkode expected";
        break;
    case V_CAP:
        if (!strcmp(value, "each")) s->num[k] = 0.0;
        else if (!strcmp(value, "sum")) s->num[k] = 1.0;
        else bad = "each or sum expected";
        break;
    case V_COMPRESSION:
        if (!strcmp(value, "zstd")) s->num[k] = TB_COMPRESSION_ZSTD;
        else if (!strcmp(value, "deflate")) s->num[k] = TB_COMPRESSION_DEFLATE;
        else bad = "zstd or deflate expected";
        break;
    case V_PATH:
        if (strlen(value) >= sizeof c->particles) bad = "path too long";
        else strcpy(c->particles, value);
        break;
    }
    if (bad) return fail_at(c, c->line, s, key, "%s, got \"%s\"", bad, value);
    double x = s->num[k];
    int is_auto = spec[k].type == V_DT && !strcmp(value, "auto");
    if ((spec[k].type == V_NUM || spec[k].type == V_DT) && !is_auto) {
        if (spec[k].bound == B_POS && !(x > 0.0))
            return fail_at(c, c->line, s, key, "must be > 0, got %s", value);
        if (spec[k].bound == B_NONNEG && !(x >= 0.0))
            return fail_at(c, c->line, s, key, "must be >= 0, got %s", value);
    }
    s->line_of[k] = c->line;
    return 1;
}

/* ---- whole-file checks and assembly ---------------------------------------- */

static int need_section(ctx *c, enum kind kind, const char *label, section **out)
{
    *out = find_section(c, kind);
    if (!*out) return fail_at(c, 0, NULL, NULL, "missing section %s", label);
    return 1;
}

static int need_keys(ctx *c, const section *s)
{
    const key_spec *spec = keys_of[s->kind];
    for (int k = 0; spec[k].name; k++)
        if (spec[k].required && !s->line_of[k])
            return fail_at(c, s->line, s, spec[k].name, "missing (required)");
    return 1;
}

/* [fill]: a lattice (lattice_density, seed, initial_speed, grow_time) or a CSV
 * file (particles, and optionally seed: default 0). */
static int build_fill(ctx *c, const section *f, tb_scene *sc)
{
    const int *at = f->line_of;
    if (at[FILL_LATTICE_DENSITY] && at[FILL_PARTICLES]) {
        int later = at[FILL_PARTICLES] > at[FILL_LATTICE_DENSITY] ? FILL_PARTICLES : FILL_LATTICE_DENSITY;
        return fail_at(c, at[later], f, fill_keys[later].name,
                       "give either lattice_density or particles, not both");
    }
    if (!at[FILL_LATTICE_DENSITY] && !at[FILL_PARTICLES])
        return fail_at(c, f->line, f, NULL, "lattice_density (a lattice fill) or particles "
                       "(a CSV file) required");
    sc->seed = f->uint[FILL_SEED];
    if (at[FILL_LATTICE_DENSITY]) {
        if (!at[FILL_SEED]) return fail_at(c, f->line, f, "seed", "missing (required with lattice_density)");
        sc->lattice_density = f->num[FILL_LATTICE_DENSITY];
        sc->initial_speed = f->num[FILL_INITIAL_SPEED];
        sc->grow_time = f->num[FILL_GROW_TIME];
        return 1;
    }
    /* the CSV gives velocities and final diameters: these would be ignored */
    if (at[FILL_INITIAL_SPEED])
        return fail_at(c, at[FILL_INITIAL_SPEED], f, "initial_speed", "only with lattice_density");
    if (at[FILL_GROW_TIME])
        return fail_at(c, at[FILL_GROW_TIME], f, "grow_time", "only with lattice_density");
    sc->lattice_density = 0.0;
    sc->initial_speed = 0.0;
    sc->grow_time = 0.0;
    /* relative to the scene's folder */
    const char *slash = strrchr(c->path, '/');
    int dirlen = (c->particles[0] == '/' || !slash) ? 0 : (int)(slash - c->path + 1);
    int w = snprintf(sc->particles_csv, sizeof sc->particles_csv, "%.*s%s", dirlen, c->path, c->particles);
    if (w < 0 || (size_t)w >= sizeof sc->particles_csv)
        return fail_at(c, at[FILL_PARTICLES], f, "particles", "resolved path too long");
    return 1;
}

static int build_species(ctx *c, tb_scene *sc)
{
    double total_share = 0.0;
    for (int k = 0; k < c->nsec; k++) {
        const section *s = &c->sec[k];
        if (s->kind != SEC_SPECIES) continue;
        if (!need_keys(c, s)) return 0;
        tb_species *sp = &sc->species[sc->nspecies++];
        strcpy(sp->name, s->name[0]);
        sp->diameter = s->num[SPECIES_DIAMETER];
        sp->spread = s->num[SPECIES_SPREAD];
        sp->gamma_s = s->num[SPECIES_GAMMA_S];
        sp->mu = s->num[SPECIES_MU];
        sp->volume_share = s->num[SPECIES_VOLUME_SHARE];
        /* the mass d^3 and inertia d^5 / 10 of every size in [d - spread, d]
         * must be normal doubles (TB_DIAMETER_MIN/MAX) */
        if (!(sp->diameter >= TB_DIAMETER_MIN && sp->diameter <= TB_DIAMETER_MAX))
            return fail_at(c, s->line_of[SPECIES_DIAMETER], s, "diameter",
                           "must be within [%g, %g] (the mass d^3 and inertia d^5/10 must be "
                           "finite), got %.10g", TB_DIAMETER_MIN, TB_DIAMETER_MAX, sp->diameter);
        if (!(sp->spread < sp->diameter)) {
            if (s->line_of[SPECIES_SPREAD])
                return fail_at(c, s->line_of[SPECIES_SPREAD], s, "spread",
                               "must be < diameter (%.10g), got %.10g", sp->diameter, sp->spread);
            return fail_at(c, s->line_of[SPECIES_DIAMETER], s, "diameter",
                           "must be > spread (default %.10g), got %.10g", sp->spread, sp->diameter);
        }
        if (!(sp->diameter - sp->spread >= TB_DIAMETER_MIN)) {
            int line = s->line_of[SPECIES_SPREAD] ? s->line_of[SPECIES_SPREAD] : s->line;
            return fail_at(c, line, s, "spread", "leaves a smallest diameter d - spread = %.10g, "
                           "below %g (the mass d^3 must be a normal number)",
                           sp->diameter - sp->spread, TB_DIAMETER_MIN);
        }
        total_share += sp->volume_share;
    }
    if (sc->nspecies == 0) return fail_at(c, 0, NULL, NULL, "no [species NAME] section (1 to %d needed)",
                                          TB_MAX_SPECIES);
    for (int a = 0; a < sc->nspecies; a++) sc->species[a].volume_share /= total_share;

    /* unlike pairs take the lower of the two values unless [pair] says */
    for (int a = 0; a < sc->nspecies; a++)
        for (int b = 0; b < sc->nspecies; b++) {
            const tb_species *A = &sc->species[a], *B = &sc->species[b];
            sc->gamma_s_pair[a][b] = fmin(A->gamma_s, B->gamma_s);
            sc->mu_pair[a][b] = fmin(A->mu, B->mu);
        }
    for (int k = 0; k < c->nsec; k++) {
        const section *s = &c->sec[k];
        if (s->kind != SEC_PAIR) continue;
        int a = tb_scene_species_index(sc, s->name[0]);
        int b = tb_scene_species_index(sc, s->name[1]);
        if (a < 0 || b < 0)
            return fail_at(c, s->line, s, NULL, "unknown species %s", a < 0 ? s->name[0] : s->name[1]);
        if (s->line_of[PAIR_GAMMA_S])
            sc->gamma_s_pair[a][b] = sc->gamma_s_pair[b][a] = s->num[PAIR_GAMMA_S];
        if (s->line_of[PAIR_MU])
            sc->mu_pair[a][b] = sc->mu_pair[b][a] = s->num[PAIR_MU];
    }
    return 1;
}

/* [output] (optional: absent means the defaults). Revolution counts need a
 * turning drum: with omega = 0 they default to off and are refused if given. */
static int build_output(ctx *c, const section *o, const section *drum, tb_scene *sc)
{
    section dflt;
    if (!o) {
        memset(&dflt, 0, sizeof dflt);
        dflt.kind = SEC_OUTPUT;
        strcpy(dflt.label, "[output]");
        for (int k = 0; output_keys[k].name; k++) dflt.num[k] = output_keys[k].dflt;
        o = &dflt;
    }
    const int *at = o->line_of;
    tb_output_spec *out = &sc->output;
    int turns = sc->omega > 0.0;
    static const int rev_keys[] = {OUT_PROFILE_EVERY, OUT_FRAME_EVERY, OUT_DENSE_FROM,
                                   OUT_DENSE_TO, OUT_DENSE_EVERY};
    for (size_t k = 0; !turns && k < sizeof rev_keys / sizeof *rev_keys; k++)
        if (at[rev_keys[k]])
            return fail_at(c, at[rev_keys[k]], o, output_keys[rev_keys[k]].name,
                           "counts revolutions, but the drum does not turn (omega = 0); use "
                           "profile_every_steps or frame_every_steps");
    out->profile_every = at[OUT_PROFILE_EVERY] ? (int64_t)o->uint[OUT_PROFILE_EVERY]
                       : turns ? OUTPUT_PROFILE_EVERY_DEFAULT : 0;
    out->frame_every = at[OUT_FRAME_EVERY] ? (int64_t)o->uint[OUT_FRAME_EVERY]
                     : turns ? OUTPUT_FRAME_EVERY_DEFAULT : 0;
    out->slice_width = o->num[OUT_SLICE_WIDTH];
    out->frame_velocities = o->num[OUT_FRAME_VELOCITIES] != 0.0;
    out->profile_every_steps = (int64_t)o->uint[OUT_PROFILE_EVERY_STEPS];
    out->frame_every_steps = (int64_t)o->uint[OUT_FRAME_EVERY_STEPS];
    out->compression = (int)o->num[OUT_COMPRESSION];

    /* the dense schedule: all three keys or none */
    int ndense = !!at[OUT_DENSE_FROM] + !!at[OUT_DENSE_TO] + !!at[OUT_DENSE_EVERY];
    out->frame_dense_from = out->frame_dense_to = out->frame_dense_every = 0;
    if (ndense > 0 && ndense < 3) {
        int k = !at[OUT_DENSE_FROM] ? OUT_DENSE_FROM : !at[OUT_DENSE_TO] ? OUT_DENSE_TO : OUT_DENSE_EVERY;
        return fail_at(c, o->line, o, output_keys[k].name,
                       "missing (frame_dense_from, frame_dense_to and frame_dense_every go together)");
    }
    if (ndense == 3) {
        out->frame_dense_from = (int64_t)o->uint[OUT_DENSE_FROM];
        out->frame_dense_to = (int64_t)o->uint[OUT_DENSE_TO];
        out->frame_dense_every = (int64_t)o->uint[OUT_DENSE_EVERY];
        if (out->frame_dense_from < 1)
            return fail_at(c, at[OUT_DENSE_FROM], o, "frame_dense_from",
                           "must be >= 1 (revolution 0 is never sampled), got 0");
        if (out->frame_dense_to < out->frame_dense_from)
            return fail_at(c, at[OUT_DENSE_TO], o, "frame_dense_to",
                           "must be >= frame_dense_from (%lld), got %lld",
                           (long long)out->frame_dense_from, (long long)out->frame_dense_to);
        if (out->frame_dense_every < 1)
            return fail_at(c, at[OUT_DENSE_EVERY], o, "frame_dense_every", "must be >= 1, got 0");
    }

    /* ceil(L / w) slices, bounded so that a profile stays small */
    int profiles = out->profile_every > 0 || out->profile_every_steps > 0;
    if (profiles && !(sc->length / out->slice_width <= OUTPUT_MAX_SLICES)) {
        int line = at[OUT_SLICE_WIDTH] ? at[OUT_SLICE_WIDTH] : o->line ? o->line : drum->line;
        return fail_at(c, line, o, "slice_width", "%.10g gives more than %d slices of the drum's "
                       "length %.10g", out->slice_width, OUTPUT_MAX_SLICES, sc->length);
    }
    return 1;
}

/* The line of key k in section s, or the section's own when it is absent. */
static int key_line(const section *s, int k)
{
    return s->line_of[k] ? s->line_of[k] : s->line;
}

static const section *species_section(const ctx *c, int index)
{
    for (int k = 0, a = 0; k < c->nsec; k++)
        if (c->sec[k].kind == SEC_SPECIES && a++ == index) return &c->sec[k];
    return NULL;
}

int64_t tb_particles_memory_bound(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || size <= 0) return INT32_MAX;   /* cannot tell: the id bound only */
    double n = (double)pages * (double)size / TB_PARTICLE_BYTES;
    return n < (double)INT32_MAX ? (int64_t)n : INT32_MAX;
}

/* What makes a run impossible rather than merely odd, refused by the key
 * that causes it: particles that do not fit the drum, a time step that is
 * not a number, step counts beyond TB_STEP_MAX (a revolution, the target,
 * the settling), a neighbour grid beyond TB_MAX_CELLS, a lattice of more
 * particles than ids or memory allow. Every product is formed in double and
 * compared before anything is converted to an integer. */
static int check_run_bounds(ctx *c, const section *drum, const section *fill, const section *run,
                            tb_scene *sc)
{
    double D = sc->diameter, L = sc->length, dbig = 0.0;
    for (int a = 0; a < sc->nspecies; a++) {
        const tb_species *sp = &sc->species[a];
        dbig = fmax(dbig, sp->diameter);
        /* (a drum too short, or too narrow for a lattice site, is the
         * fill's "empty drum") */
        if (sp->diameter > D) {
            const section *s = species_section(c, a);
            return fail_at(c, s ? key_line(s, SPECIES_DIAMETER) : 0, s, "diameter",
                           "%.10g is wider than the drum ([drum] diameter %.10g)", sp->diameter, D);
        }
    }
    double dt = sc->dt;
    if (!(isfinite(dt) && dt > 0.0))
        return fail_at(c, key_line(run, RUN_DT), run, "dt", "%s gives %g: a time step must be a "
                       "finite number > 0", sc->dt_auto ? "auto" : "the value", dt);
    if (sc->omega > 0.0) {
        double period = 2.0 * M_PI / sc->omega, per_rev = period / dt;
        if (!(per_rev <= (double)TB_STEP_MAX))
            return fail_at(c, key_line(drum, DRUM_OMEGA), drum, "omega",
                           "%.10g: a revolution (2 pi / omega = %.6g) is %.6g steps of dt = %.6g%s, "
                           "more than the largest step %lld (2^53)", sc->omega, period, per_rev, dt,
                           sc->dt_auto ? " (auto)" : "", (long long)TB_STEP_MAX);
        /* several revolutions would end at one step: --revs and the
         * per-revolution output could not tell them apart */
        if (!(per_rev >= 1.0))
            return fail_at(c, key_line(drum, DRUM_OMEGA), drum, "omega",
                           "%.10g: a revolution (2 pi / omega = %.6g) is shorter than one step "
                           "dt = %.6g", sc->omega, period, dt);
        double end = ceil((double)sc->revolutions * period / dt);
        if (!(end <= (double)TB_STEP_MAX))
            return fail_at(c, key_line(run, RUN_REVOLUTIONS), run, "revolutions",
                           "%lld: the run would end at step %.6g (%.6g steps a revolution), beyond "
                           "the largest step %lld (2^53)", (long long)sc->revolutions, end, per_rev,
                           (long long)TB_STEP_MAX);
    }
    if (sc->lattice_density > 0.0 && !(ceil(sc->grow_time / dt) <= (double)TB_STEP_MAX))
        return fail_at(c, key_line(fill, FILL_GROW_TIME), fill, "grow_time",
                       "%.10g: the settling would take %.6g steps of dt = %.6g, more than the "
                       "largest step %lld (2^53)", sc->grow_time, ceil(sc->grow_time / dt), dt,
                       (long long)TB_STEP_MAX);
    /* the grid of engine/physics/neighbor.c, with cells no larger than the biggest
     * particle (the real cells also hold the skin: fewer of them) */
    double across = (D + 2.0 * dbig) / dbig, along = (L + 2.0 * dbig) / dbig;
    double cells = across * across * along;
    if (!(cells <= (double)TB_MAX_CELLS)) {
        int k = along > across ? DRUM_LENGTH : DRUM_DIAMETER;
        return fail_at(c, key_line(drum, k), drum, drum_keys[k].name,
                       "a drum %.6g long and %.6g across for particles of at most %.6g needs a "
                       "neighbour grid of %.3g cells, more than %lld (2^28)", L, D, dbig, cells,
                       (long long)TB_MAX_CELLS);
    }
    /* the lattice's count, from the area of the disc its sites fill (the
     * exact count differs by the sites along its rim) */
    if (sc->lattice_density > 0.0) {
        double a = cbrt(1.0 / sc->lattice_density), rmax = 0.5 * D - dbig;
        double n = rmax > 0.0 ? M_PI * (rmax / a) * (rmax / a) * floor(L / a) : 0.0;
        int64_t fit = tb_particles_memory_bound();
        if (!(n <= (double)fit))
            return fail_at(c, key_line(fill, FILL_LATTICE_DENSITY), fill, "lattice_density",
                           "%.10g fills the drum with about %.3g particles, more than %lld (%s)",
                           sc->lattice_density, n, (long long)fit,
                           fit < INT32_MAX ? "what this machine's memory holds at "
                           TB_PARTICLE_BYTES_TEXT " bytes a particle" : "the ids are 32-bit");
    }
    return 1;
}

static int build_scene(ctx *c, tb_scene *sc)
{
    section *drum, *contact, *fill, *run;
    if (!need_section(c, SEC_DRUM, "[drum]", &drum) || !need_keys(c, drum)) return 0;
    if (!need_section(c, SEC_CONTACT, "[contact]", &contact) || !need_keys(c, contact)) return 0;
    if (!build_species(c, sc)) return 0;
    if (!need_section(c, SEC_FILL, "[fill]", &fill) || !build_fill(c, fill, sc)) return 0;
    if (!need_section(c, SEC_RUN, "[run]", &run) || !need_keys(c, run)) return 0;

    sc->length = drum->num[DRUM_LENGTH];
    sc->diameter = drum->num[DRUM_DIAMETER];
    sc->omega = drum->num[DRUM_OMEGA];
    sc->gravity = drum->num[DRUM_GRAVITY];
    sc->wall_rough = drum->num[DRUM_WALL] != 0.0;
    sc->end_plates_rough = drum->num[DRUM_END_PLATES] != 0.0;

    sc->kn = contact->num[CONTACT_KN];
    sc->gamma_n = contact->num[CONTACT_GAMMA_N];
    sc->kg = contact->num[CONTACT_KG];
    sc->history_reset = contact->num[CONTACT_HISTORY_RESET];
    sc->friction_cap_sum = contact->num[CONTACT_FRICTION_CAP] != 0.0;

    sc->revolutions = (int64_t)run->uint[RUN_REVOLUTIONS];
    sc->damping_predicted = run->num[RUN_DAMPING_VELOCITY] != 0.0;
    sc->dt_auto = run->num[RUN_DT] == 0.0;
    sc->dt = sc->dt_auto ? tb_scene_auto_dt(sc) : run->num[RUN_DT];
    sc->integrator = (int)run->num[RUN_INTEGRATOR];
    sc->rtol = run->num[RUN_RTOL];
    sc->atol = run->num[RUN_ATOL];
    if (!check_run_bounds(c, drum, fill, run, sc)) return 0;
    return build_output(c, find_section(c, SEC_OUTPUT), drum, sc);
}

static int read_file(const char *path, char **buf, size_t *len, tb_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) return tb_fail(err, TB_EIO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 4096, n = 0;
    char *b = malloc(cap);
    while (b) {
        n += fread(b + n, 1, cap - n, f);
        if (n < cap) break;
        char *nb = realloc(b, cap *= 2);
        if (!nb) { free(b); b = NULL; }
        else b = nb;
    }
    int bad = !b ? TB_ENOMEM : ferror(f) ? TB_EIO : TB_OK;
    fclose(f);
    if (bad) {
        free(b);
        return tb_fail(err, bad, "%s: cannot read%s", path, bad == TB_ENOMEM ? ": out of memory" : "");
    }
    *buf = b;
    *len = n;
    return TB_OK;
}

int tb_scene_load(const char *path, tb_scene *out, tb_error *err)
{
    if (strlen(path) >= TB_PATH_MAX) return tb_fail(err, TB_EINVAL, "%.64s...: path too long", path);
    char *buf = NULL;
    size_t len = 0;
    int rc = read_file(path, &buf, &len, err);
    if (rc) return rc;

    ctx *c = calloc(1, sizeof *c);
    tb_scene *sc = calloc(1, sizeof *sc);
    if (!c || !sc) {
        free(c); free(sc); free(buf);
        return tb_fail(err, TB_ENOMEM, "%s: out of memory", path);
    }
    c->path = path;
    c->buf = buf;
    c->len = len;
    c->err = err;
    strcpy(sc->path, path);

    int syntax = ini_parse_stream(read_line, c, handle_key, c);
    /* inih returns the first line it could not parse or whose handler
     * failed; ours are reported with their own message */
    if (syntax > 0 && (!c->failed || syntax < c->err_line)) {
        c->failed = 0;
        fail_at(c, syntax, NULL, NULL, "expected \"key = value\", a [section] or a comment");
    }
    if (!c->failed) build_scene(c, sc);
    rc = c->failed ? c->code : TB_OK;
    if (rc == TB_OK) *out = *sc;
    free(c); free(sc); free(buf);
    return rc;
}

int tb_scene_species_index(const tb_scene *sc, const char *name)
{
    for (int a = 0; a < sc->nspecies; a++)
        if (!strcmp(sc->species[a].name, name)) return a;
    return -1;
}

/* ---- time scales ----------------------------------------------------------- */

/* The time scales live in stability.c: the collision time of the lightest
 * pair, and dt = auto = min(accuracy bound, multi-contact stability bound). */
double tb_scene_contact_time(const tb_scene *sc)
{
    tb_stability st;
    tb_stability_from_scene(sc, &st);
    return st.t_c;
}

double tb_scene_auto_dt(const tb_scene *sc)
{
    tb_stability st;
    tb_stability_from_scene(sc, &st);
    return st.auto_dt;
}

/* ---- physics hash ---------------------------------------------------------- */

typedef struct bytes {
    unsigned char b[4096];   /* 8 species need under 2 kB */
    size_t n;
} bytes;

static void put_u64(bytes *o, uint64_t x)
{
    for (int k = 0; k < 8; k++) o->b[o->n++] = (unsigned char)(x >> (8 * k));  /* little-endian */
}

static void put_f64(bytes *o, double x)
{
    uint64_t u;
    if (x == 0.0) x = 0.0;   /* one zero */
    memcpy(&u, &x, sizeof u);
    put_u64(o, u);
}

static void put_str(bytes *o, const char *s)
{
    size_t n = strlen(s);
    put_u64(o, n);
    memcpy(o->b + o->n, s, n);
    o->n += n;
}

/* A canonical byte string of everything that decides the trajectory, in a
 * fixed order (version tag first so that a layout change changes every hash).
 * Not hashed: revolutions, [output], the CSV's path, the file's own path. */
void tb_scene_physics_hash(const tb_scene *sc, char hex[33])
{
    bytes o = {.n = 0};
    bytes *b = &o;
    put_str(b, "tumbler scene physics v1");
    put_f64(b, sc->length); put_f64(b, sc->diameter);
    put_f64(b, sc->omega); put_f64(b, sc->gravity);
    put_u64(b, (uint64_t)sc->wall_rough); put_u64(b, (uint64_t)sc->end_plates_rough);
    put_f64(b, sc->kn); put_f64(b, sc->gamma_n); put_f64(b, sc->kg); put_f64(b, sc->history_reset);
    put_u64(b, (uint64_t)sc->nspecies);
    for (int a = 0; a < sc->nspecies; a++) {
        const tb_species *sp = &sc->species[a];
        put_str(b, sp->name);
        put_f64(b, sp->diameter); put_f64(b, sp->spread);
        put_f64(b, sp->gamma_s); put_f64(b, sp->mu); put_f64(b, sp->volume_share);
    }
    for (int a = 0; a < sc->nspecies; a++)
        for (int c = 0; c < sc->nspecies; c++) put_f64(b, sc->gamma_s_pair[a][c]);
    for (int a = 0; a < sc->nspecies; a++)
        for (int c = 0; c < sc->nspecies; c++) put_f64(b, sc->mu_pair[a][c]);
    put_u64(b, sc->lattice_density > 0.0 ? 0 : 1);   /* the fill's form */
    put_f64(b, sc->lattice_density); put_u64(b, sc->seed);
    put_f64(b, sc->initial_speed); put_f64(b, sc->grow_time);
    put_f64(b, sc->dt);
    put_u64(b, (uint64_t)sc->damping_predicted);
    /* only when not MODEL.md's reading, so that every earlier scene keeps its hash */
    if (sc->friction_cap_sum) put_str(b, "friction_cap sum");
    /* only for ARKODE, so that every Verlet scene keeps its hash */
    if (sc->integrator == TB_INTEGRATOR_ARKODE) {
        put_str(b, "arkode");
        put_f64(b, sc->rtol); put_f64(b, sc->atol);
    }

    XXH128_canonical_t canon;
    XXH128_canonicalFromHash(&canon, XXH3_128bits(b->b, b->n));
    for (int k = 0; k < 16; k++) snprintf(hex + 2 * k, 3, "%02x", canon.digest[k]);
}
