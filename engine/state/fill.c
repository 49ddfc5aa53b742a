/* The initial state (MODEL.md "Initial state", docs/scene.md "[fill]"):
 * a simple cubic lattice with random species and velocity directions, or the
 * particles of a CSV file. */
#include "fill.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "pairlist.h"
#include "rng.h"

/* Uniform integer in [0, bound), unbiased: draws below 2^64 mod bound are
 * rejected so that every residue is equally likely. */
static uint64_t rng_below(uint64_t st[4], uint64_t bound)
{
    uint64_t threshold = (0 - bound) % bound;
    for (;;) {
        uint64_t r = tb_rng_next(st);
        if (r >= threshold) return r % bound;
    }
}

/* <d^3> over diameters uniform in [d - s, d] */
static double mean_cube(double d, double s)
{
    if (s == 0.0) return d * d * d;
    double lo = d - s;
    return (d * d * d * d - lo * lo * lo * lo) / (4.0 * s);
}

/* Populations with the volume shares of the scene: N_c proportional to
 * share_c / <d^3>_c, rounded to integers summing to n by largest remainder
 * (ties to the lower species index). */
static void species_counts(const tb_scene *sc, int64_t n, int64_t count[TB_MAX_SPECIES])
{
    double w[TB_MAX_SPECIES], wsum = 0.0, frac[TB_MAX_SPECIES];
    for (int c = 0; c < sc->nspecies; c++) {
        w[c] = sc->species[c].volume_share / mean_cube(sc->species[c].diameter, sc->species[c].spread);
        wsum += w[c];
    }
    int64_t given = 0;
    for (int c = 0; c < sc->nspecies; c++) {
        double q = (double)n * w[c] / wsum;
        /* range-checked before the cast: a NaN or out-of-range share (the
         * scene's bounds exclude it) must not make a count of 2^63, which
         * the loop below would then walk */
        double whole = floor(q);
        count[c] = whole >= 0.0 && whole <= (double)(n - given) ? (int64_t)whole : 0;
        frac[c] = q - (double)count[c];
        if (!(frac[c] >= 0.0)) frac[c] = 0.0;
        given += count[c];
    }
    for (; given < n; given++) {
        int best = 0;
        for (int c = 1; c < sc->nspecies; c++)
            if (frac[c] > frac[best]) best = c;
        count[best]++;
        frac[best] = -1.0;
    }
}

/* A direction uniform on the sphere by rejection from the cube [-1,1)^3:
 * only arithmetic and sqrt, which IEEE rounds exactly, so it is portable. */
static tb_vec3 random_direction(uint64_t st[4])
{
    for (;;) {
        double x = 2.0 * tb_rng_uniform(st) - 1.0;
        double y = 2.0 * tb_rng_uniform(st) - 1.0;
        double z = 2.0 * tb_rng_uniform(st) - 1.0;
        double r2 = x * x + y * y + z * z;
        if (r2 > 0.0 && r2 <= 1.0) {
            double r = sqrt(r2);
            return (tb_vec3){x / r, y / r, z / r};
        }
    }
}

/* ---- lattice --------------------------------------------------------------- */

/* Sites (i+1/2)a, (j+1/2)a, (k+1/2)a, kept if rho <= R - d_b (d_b: the largest
 * nominal diameter), k = 0 .. floor(L/a)-1. A relative 1e-12 lets sites that
 * lie exactly on a bound in exact arithmetic count on every machine.
 * Particle order (= id): layer k slowest, then j, then i fastest. Random
 * numbers, in this order: the species shuffle (Fisher-Yates, from the last
 * site down), then per particle in id order its diameter d_c - spread u,
 * then its direction (3 per try). */
static int fill_lattice(tb_sim *s, const tb_scene *sc, tb_error *err)
{
    const double tol = 1e-12;
    double a = cbrt(1.0 / sc->lattice_density);
    double R = 0.5 * sc->diameter;
    double dbig = 0.0;
    for (int c = 0; c < sc->nspecies; c++) dbig = fmax(dbig, sc->species[c].diameter);
    double rmax = R - dbig;
    double layers = floor(sc->length / a * (1.0 + tol));
    if (rmax < 0.0 || layers < 1.0)
        return tb_fail(err, TB_EINVAL, "%s: [fill] empty drum: the lattice of spacing %.6g fits no "
                       "site (R - d_b = %.6g, L = %.6g)", sc->path, a, rmax, sc->length);
    /* refuse before looping over a hopeless lattice; ids are int32 */
    double m = ceil(rmax / a) + 1.0;
    if (!((2.0 * m) * (2.0 * m) * layers <= (double)INT32_MAX))   /* also NaN */
        return tb_fail(err, TB_EINVAL, "%s: [fill] lattice_density: the lattice would hold more "
                       "than %d particles", sc->path, INT32_MAX);

    int64_t M = (int64_t)m, nsite = 0;
    double *sx = malloc((size_t)(4 * M * M + 1) * sizeof *sx);
    double *sy = malloc((size_t)(4 * M * M + 1) * sizeof *sy);
    if (!sx || !sy) {
        free(sx); free(sy);
        return tb_fail(err, TB_ENOMEM, "%s: out of memory building the lattice", sc->path);
    }
    double r2max = rmax * rmax * (1.0 + tol);
    for (int64_t j = -M; j < M; j++)
        for (int64_t i = -M; i < M; i++) {
            double x = ((double)i + 0.5) * a, y = ((double)j + 0.5) * a;
            if (x * x + y * y <= r2max) { sx[nsite] = x; sy[nsite] = y; nsite++; }
        }
    int64_t nlayer = (int64_t)layers, n = nsite * nlayer;
    if (n == 0) {
        free(sx); free(sy);
        return tb_fail(err, TB_EINVAL, "%s: [fill] empty drum: the lattice of spacing %.6g fits no "
                       "site within R - d_b = %.6g of the axis", sc->path, a, rmax);
    }
    int rc = tb_sim_create(s, sc, n, err);
    if (rc) { free(sx); free(sy); return rc; }

    tb_rng_seed(s->rng, sc->seed);
    int64_t count[TB_MAX_SPECIES];
    species_counts(sc, n, count);
    for (int64_t p = 0, c = 0; c < sc->nspecies; c++)
        for (int64_t q = 0; q < count[c]; q++) s->species[p++] = (int32_t)c;
    for (int64_t p = n - 1; p > 0; p--) {
        int64_t q = (int64_t)rng_below(s->rng, (uint64_t)p + 1);
        int32_t t = s->species[p];
        s->species[p] = s->species[q];
        s->species[q] = t;
    }

    double dmax = 0.0;
    for (int64_t p = 0; p < n; p++) {
        const tb_species *sp = &sc->species[s->species[p]];
        int64_t k = p / nsite, site = p % nsite;
        s->id[p] = (int32_t)p;
        s->pos[p] = (tb_vec3){sx[site], sy[site], ((double)k + 0.5) * a};
        s->diameter[p] = sp->diameter - sp->spread * tb_rng_uniform(s->rng);
        tb_vec3 e = random_direction(s->rng);
        s->vel[p] = (tb_vec3){sc->initial_speed * e.x, sc->initial_speed * e.y, sc->initial_speed * e.z};
        s->omega[p] = (tb_vec3){0.0, 0.0, 0.0};
        dmax = fmax(dmax, s->diameter[p]);
    }
    free(sx); free(sy);

    /* The lattice is denser than the big particles allow: start them at a
     * size that fits the spacing (5% clear) and grow them over grow_time. */
    s->grow_scale0 = fmin(1.0, 0.95 * a / dmax);
    s->grow_steps = 0;
    double grow_steps = ceil(sc->grow_time / sc->dt);
    if (s->grow_scale0 < 1.0 && sc->grow_time > 0.0) {
        if (!(grow_steps <= (double)TB_STEP_MAX)) {   /* the scene's bounds refuse it first */
            tb_sim_free(s);
            return tb_fail(err, TB_EINVAL, "%s: [fill] grow_time: %.6g steps of settling, more "
                           "than the largest step %lld", sc->path, grow_steps, (long long)TB_STEP_MAX);
        }
        s->grow_steps = (int64_t)grow_steps;
    } else {
        s->grow_scale0 = 1.0;
    }
    for (int64_t p = 0; p < n; p++) s->dcontact[p] = s->diameter[p] * s->grow_scale0;
    tb_sim_set_masses(s);
    return TB_OK;
}

/* ---- CSV ---------------------------------------------------------------------- */

#define CSV_COLUMNS 11
static const char *const csv_column[CSV_COLUMNS] = {
    "species", "d", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};

typedef struct csv_row {
    int32_t species;
    int line;
    double v[CSV_COLUMNS - 1];   /* d, x, y, z, vx, vy, vz, wx, wy, wz */
} csv_row;

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n')) e--;
    *e = '\0';
    return s;
}

/* Splits one data line into a row, or says what is wrong with it. */
static int csv_parse_row(const tb_scene *sc, const char *file, int line, char *text,
                         csv_row *row, tb_error *err)
{
    char *field[CSV_COLUMNS];
    int nf = 0;
    for (char *p = text;; ) {
        char *comma = strchr(p, ',');
        if (comma) *comma = '\0';
        if (nf < CSV_COLUMNS) field[nf] = trim(p);
        nf++;
        if (!comma) break;
        p = comma + 1;
    }
    if (nf != CSV_COLUMNS)
        return tb_fail(err, TB_EINVAL, "%s:%d: %d columns, expected %d "
                       "(species,d,x,y,z,vx,vy,vz,wx,wy,wz)", file, line, nf, CSV_COLUMNS);
    row->line = line;
    row->species = tb_scene_species_index(sc, field[0]);
    if (row->species < 0) {
        char names[TB_MAX_SPECIES * (TB_NAME_MAX + 2)] = "";
        for (int c = 0; c < sc->nspecies; c++) {
            strcat(names, c ? ", " : "");
            strcat(names, sc->species[c].name);
        }
        return tb_fail(err, TB_EINVAL, "%s:%d: species: unknown species \"%s\" (the scene has %s)",
                       file, line, field[0], names);
    }
    for (int k = 1; k < CSV_COLUMNS; k++) {
        char *end;
        errno = 0;
        double x = strtod(field[k], &end);
        if (end == field[k] || *end != '\0')
            return tb_fail(err, TB_EINVAL, "%s:%d: %s: number expected, got \"%s\"",
                           file, line, csv_column[k], field[k]);
        if (!isfinite(x) || errno == ERANGE)
            return tb_fail(err, TB_EINVAL, "%s:%d: %s: finite number in range expected, got \"%s\"",
                           file, line, csv_column[k], field[k]);
        row->v[k - 1] = x;
    }
    return TB_OK;
}

/* Inside the drum: centre inside, and overlapping the curved wall or an end
 * plate by at most TB_FILL_BOUNDARY_OVERLAP of the diameter (a contact). */
static int csv_check_inside(const tb_scene *sc, const char *file, const csv_row *r, tb_error *err)
{
    double d = r->v[0], x = r->v[1], y = r->v[2], z = r->v[3];
    double R = 0.5 * sc->diameter, L = sc->length, rho = sqrt(x * x + y * y);
    if (!(d > 0.0))
        return tb_fail(err, TB_EINVAL, "%s:%d: d: must be > 0, got %.10g", file, r->line, d);
    if (rho > R || z < 0.0 || z > L)
        return tb_fail(err, TB_EINVAL, "%s:%d: particle outside the drum: centre (%.6g, %.6g, %.6g), "
                       "drum radius %.6g, length %.6g", file, r->line, x, y, z, R, L);
    const double deep = TB_FILL_BOUNDARY_OVERLAP * d, pct = 100.0 * TB_FILL_BOUNDARY_OVERLAP;
    if (rho + 0.5 * d - R > deep)
        return tb_fail(err, TB_EINVAL, "%s:%d: particle outside the drum: overlaps the curved wall "
                       "by %.6g, more than %.0f%% of its diameter", file, r->line, rho + 0.5 * d - R, pct);
    if (0.5 * d - z > deep)
        return tb_fail(err, TB_EINVAL, "%s:%d: particle outside the drum: overlaps the end plate "
                       "z = 0 by %.6g, more than %.0f%% of its diameter", file, r->line, 0.5 * d - z, pct);
    if (z + 0.5 * d - L > deep)
        return tb_fail(err, TB_EINVAL, "%s:%d: particle outside the drum: overlaps the end plate "
                       "z = L by %.6g, more than %.0f%% of its diameter", file, r->line, z + 0.5 * d - L, pct);
    return TB_OK;
}

typedef struct cell_key { int64_t c[3]; int64_t p; } cell_key;

static int cmp_cell(const void *A, const void *B)
{
    const cell_key *a = A, *b = B;
    for (int k = 0; k < 3; k++)
        if (a->c[k] != b->c[k]) return a->c[k] < b->c[k] ? -1 : 1;
    return (a->p > b->p) - (a->p < b->p);
}

/* The first entry of the sorted keys in cell c, or n. */
static int64_t cell_first(const cell_key *key, int64_t n, const int64_t c[3])
{
    int64_t lo = 0, hi = n;
    cell_key probe = {{c[0], c[1], c[2]}, -1};
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (cmp_cell(&key[mid], &probe) < 0) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* floor(x) as a cell index, range-checked before the cast. The centres are
 * inside the drum and the cells at least 1e-9 of its size, so indices stay
 * below ~2e9; the clamp only keeps the conversion defined. */
static int64_t cell_index(double x)
{
    double c = floor(x);
    if (!(c > -0x1p62)) return INT64_MIN / 2;   /* also NaN */
    if (!(c < 0x1p62)) return INT64_MAX / 2;
    return (int64_t)c;
}

/* Coincident particles: centres closer than 5% of their mean diameter. The
 * particles are sorted into cells no smaller than the largest such distance,
 * so only the 27 cells around each need looking at: O(n log n). Reports the
 * first offending particle in file order. */
static int csv_check_apart(const tb_scene *sc, const char *file, const csv_row *row, int64_t n,
                           tb_error *err)
{
    double dmax = 0.0;
    for (int64_t p = 0; p < n; p++) dmax = fmax(dmax, row[p].v[0]);
    /* a floor on the cell size keeps the indices small for tiny particles */
    double h = fmax(0.05 * dmax, 1e-9 * (sc->length + sc->diameter));
    double R = 0.5 * sc->diameter;
    cell_key *key = malloc((size_t)(n ? n : 1) * sizeof *key);
    if (!key) return tb_fail(err, TB_ENOMEM, "%s: out of memory checking the particles", file);
    for (int64_t p = 0; p < n; p++) {
        key[p].c[0] = cell_index((row[p].v[1] + R) / h);
        key[p].c[1] = cell_index((row[p].v[2] + R) / h);
        key[p].c[2] = cell_index(row[p].v[3] / h);
        key[p].p = p;
    }
    qsort(key, (size_t)n, sizeof *key, cmp_cell);
    int64_t *home = malloc((size_t)(n ? n : 1) * sizeof *home);
    if (!home) { free(key); return tb_fail(err, TB_ENOMEM, "%s: out of memory checking the particles", file); }
    for (int64_t k = 0; k < n; k++) home[key[k].p] = k;

    int rc = TB_OK;
    for (int64_t p = 0; p < n && rc == TB_OK; p++) {
        const int64_t *c = key[home[p]].c;
        int64_t partner = -1;
        double partner_dist = 0.0;
        for (int dx = -1; dx <= 1; dx++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dz = -1; dz <= 1; dz++) {
                    int64_t nc[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
                    for (int64_t k = cell_first(key, n, nc); k < n; k++) {
                        if (key[k].c[0] != nc[0] || key[k].c[1] != nc[1] || key[k].c[2] != nc[2]) break;
                        int64_t q = key[k].p;
                        if (q >= p) continue;   /* each pair once, found at its later particle */
                        double ex = row[p].v[1] - row[q].v[1], ey = row[p].v[2] - row[q].v[2];
                        double ez = row[p].v[3] - row[q].v[3];
                        double dist = sqrt(ex * ex + ey * ey + ez * ez);
                        double limit = 0.05 * 0.5 * (row[p].v[0] + row[q].v[0]);
                        if (dist < limit && (partner < 0 || q < partner)) { partner = q; partner_dist = dist; }
                    }
                }
        if (partner >= 0)
            rc = tb_fail(err, TB_EINVAL, "%s:%d: particle coincides with the one on line %d (centres "
                         "%.6g apart, less than 5%% of their mean diameter)", file, row[p].line,
                         row[partner].line, partner_dist);
    }
    free(key);
    free(home);
    return rc;
}

/* [choice] A line of the particles file: at most 4096 bytes. A row of 11
 * numbers written exactly (%.17g, as `tumbler export` does) is under 300;
 * the bound keeps one line from taking unbounded memory. */
#define CSV_MAX_LINE 4096
/* The shortest data row: 11 one-character fields and 10 commas. */
#define CSV_MIN_ROW 21

/* One line into buf (without its newline): 1, or 0 at the end of the file,
 * or -1 when it is longer than CSV_MAX_LINE, -2 when it holds a NUL byte. */
static int csv_read_line(FILE *f, char buf[CSV_MAX_LINE + 1])
{
    size_t n = 0;
    int ch, nul = 0;
    while ((ch = getc_unlocked(f)) != EOF && ch != '\n') {
        if (ch == '\0') nul = 1;
        if (n == CSV_MAX_LINE) return -1;
        buf[n++] = (char)ch;
    }
    buf[n] = '\0';
    if (nul) return -2;
    return ch == EOF && n == 0 ? 0 : 1;
}

/* Reads every row first, so that a bad file changes nothing. A first data
 * line whose first field is "species" is a header. Blank lines and lines
 * starting with # are skipped. Only a regular file is read (a device or a
 * pipe has no end to rely on), and no more rows than its size can hold or
 * memory can take. */
static int fill_csv(tb_sim *s, const tb_scene *sc, tb_error *err)
{
    const char *file = sc->particles_csv;
    FILE *f = fopen(file, "r");
    if (!f) return tb_fail(err, TB_EIO, "%s: cannot open the particles file: %s", file, strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st)) {
        int e = errno;
        fclose(f);
        return tb_fail(err, TB_EIO, "%s: cannot read the particles file: %s", file, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        fclose(f);
        return tb_fail(err, TB_EINVAL, "%s: [fill] particles: not a regular file (a device, pipe "
                       "or folder has no end to read to)", file);
    }
    /* as many rows as the file's bytes can hold, and memory can take */
    int64_t most = (int64_t)(st.st_size / CSV_MIN_ROW) + 1, fit = tb_particles_memory_bound();
    csv_row *row = NULL;
    int64_t n = 0, cap = 0;
    char buf[CSV_MAX_LINE + 1];
    int line = 0, seen_data = 0, rc = TB_OK, got;
    while (rc == TB_OK && (got = csv_read_line(f, buf)) != 0) {
        if (line == INT32_MAX) { rc = tb_fail(err, TB_EINVAL, "%s: more than %d lines", file, INT32_MAX); break; }
        line++;
        if (got == -1) {
            rc = tb_fail(err, TB_EINVAL, "%s:%d: line longer than %d bytes", file, line, CSV_MAX_LINE);
            break;
        }
        if (got == -2) { rc = tb_fail(err, TB_EINVAL, "%s:%d: NUL byte in line", file, line); break; }
        char *text = trim(buf);
        if (!*text || *text == '#') continue;
        if (!seen_data++) {
            const char *comma = strchr(text, ',');
            size_t first = comma ? (size_t)(comma - text) : strlen(text);
            while (first > 0 && (text[first - 1] == ' ' || text[first - 1] == '\t')) first--;
            if (first == 7 && !strncmp(text, "species", 7)) continue;
        }
        if (n >= most || n >= fit) {
            rc = n >= most ? tb_fail(err, TB_EINVAL, "%s:%d: more rows than the file's %lld bytes "
                                     "held when it was opened (it is growing?)", file, line,
                                     (long long)st.st_size)
                           : tb_fail(err, TB_EINVAL, "%s:%d: more than %lld particles (%s)", file,
                                     line, (long long)fit, fit < INT32_MAX
                                     ? "what this machine's memory holds at " TB_PARTICLE_BYTES_TEXT
                                       " bytes a particle" : "the ids are 32-bit");
            break;
        }
        if (n == cap) {
            int64_t want = cap ? 2 * cap : 1024;
            if (want > most) want = most;
            csv_row *nr = realloc(row, (size_t)want * sizeof *row);
            if (!nr) { rc = tb_fail(err, TB_ENOMEM, "%s:%d: out of memory", file, line); break; }
            row = nr;
            cap = want;
        }
        rc = csv_parse_row(sc, file, line, text, &row[n], err);
        if (rc == TB_OK) rc = csv_check_inside(sc, file, &row[n], err);
        n++;
    }
    if (rc == TB_OK && ferror(f)) rc = tb_fail(err, TB_EIO, "%s: read error", file);
    fclose(f);
    if (rc == TB_OK && n == 0)
        rc = tb_fail(err, TB_EINVAL, "%s: empty drum: the particles file has no particles", file);
    if (rc == TB_OK) rc = csv_check_apart(sc, file, row, n, err);
    if (rc == TB_OK) rc = tb_sim_create(s, sc, n, err);
    if (rc != TB_OK) { free(row); return rc; }

    tb_rng_seed(s->rng, sc->seed);
    for (int64_t p = 0; p < n; p++) {
        const double *v = row[p].v;
        s->id[p] = (int32_t)p;
        s->species[p] = row[p].species;
        s->diameter[p] = s->dcontact[p] = v[0];
        s->pos[p] = (tb_vec3){v[1], v[2], v[3]};
        s->vel[p] = (tb_vec3){v[4], v[5], v[6]};
        s->omega[p] = (tb_vec3){v[7], v[8], v[9]};
    }
    free(row);
    s->grow_scale0 = 1.0;   /* the file gives final sizes: no growth */
    s->grow_steps = 0;
    tb_sim_set_masses(s);
    return TB_OK;
}

int tb_fill(tb_sim *s, const tb_scene *sc, tb_error *err)
{
    return sc->lattice_density > 0.0 ? fill_lattice(s, sc, err) : fill_csv(s, sc, err);
}
