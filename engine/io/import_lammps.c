#include "import_lammps.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fill.h"
#include "h5util.h"
#include "scene.h"
#include "sim.h"

/* [choice] A line of a LAMMPS file: at most 64 KiB (a dump row of a few
 * dozen columns is under 1 KiB); the bound keeps one line of garbage from
 * taking unbounded memory. */
#define LMP_MAX_LINE 65536
#define LMP_MAX_TOKENS 64
/* the shortest atom row, "1 1 1 1 1 1 1": what a file's size can hold */
#define LMP_MIN_ROW 14
/* ids listed in a report */
#define LMP_LIST_IDS 20

/* One line without its newline: 1, 0 at the end, or an error. */
static int read_line(tb_lammps *L, char **text, tb_error *err)
{
    size_t n = 0;
    int ch, nul = 0;
    while ((ch = getc_unlocked(L->f)) != EOF && ch != '\n') {
        if (ch == '\0') nul = 1;
        if (n == LMP_MAX_LINE)
            return tb_fail(err, TB_EINVAL, "%s:%lld: line longer than %d bytes", L->path,
                           (long long)L->line + 1, LMP_MAX_LINE);
        L->buf[n++] = (char)ch;
    }
    if (ch == EOF && ferror(L->f)) return tb_fail(err, TB_EIO, "%s: read error", L->path);
    if (ch == EOF && n == 0) return 0;
    L->buf[n] = '\0';
    L->line++;
    if (nul) return tb_fail(err, TB_EINVAL, "%s:%lld: NUL byte in line (not a text file?)", L->path,
                            (long long)L->line);
    *text = L->buf;
    return 1;
}

/* What a short row says when it is the file's last: cut off. */
static const char *cut(const tb_lammps *L)
{
    return feof(L->f) ? " (the file ends in this line: truncated?)" : "";
}

/* Splits text in place at blanks; the number of tokens (all counted, at
 * most LMP_MAX_TOKENS stored). */
static int tokens(char *text, char **tok)
{
    int n = 0;
    for (char *p = strtok(text, " \t\r"); p; p = strtok(NULL, " \t\r")) {
        if (n < LMP_MAX_TOKENS) tok[n] = p;
        n++;
    }
    return n;
}

static int is_number(const char *t)
{
    char *end;
    errno = 0;
    double v = strtod(t, &end);
    (void)v;
    return end != t && *end == '\0';
}

static int get_double(const tb_lammps *L, const char *what, const char *t, double *v, tb_error *err)
{
    char *end;
    errno = 0;
    double x = strtod(t, &end);
    if (end == t || *end)
        return tb_fail(err, TB_EINVAL, "%s:%lld: %s: number expected, got \"%.40s\"", L->path,
                       (long long)L->line, what, t);
    if (!isfinite(x) || errno == ERANGE)
        return tb_fail(err, TB_EINVAL, "%s:%lld: %s: finite number in range expected, got \"%.40s\"",
                       L->path, (long long)L->line, what, t);
    *v = x;
    return TB_OK;
}

static int get_int(const tb_lammps *L, const char *what, const char *t, int64_t lo, int64_t hi,
                   int64_t *v, tb_error *err)
{
    char *end;
    errno = 0;
    long long x = strtoll(t, &end, 10);
    if (end == t || *end || errno == ERANGE || x < lo || x > hi)
        return tb_fail(err, TB_EINVAL, "%s:%lld: %s: integer in %lld..%lld expected, got \"%.40s\"",
                       L->path, (long long)L->line, what, (long long)lo, (long long)hi, t);
    *v = x;
    return TB_OK;
}

static tb_lammps_atom *new_atom(tb_lammps *L, tb_error *err)
{
    if (L->n >= L->most || L->n >= INT32_MAX) {
        L->fail = tb_fail(err, TB_EINVAL, "%s:%lld: more atoms than %s", L->path, (long long)L->line,
                L->n >= INT32_MAX ? "tumbler's 32-bit ids allow" : "the file's size can hold");
        return NULL;
    }
    if (L->n == L->cap) {
        int64_t want = L->cap ? 2 * L->cap : 1024;
        if (want > L->most) want = L->most;
        tb_lammps_atom *na = realloc(L->a, (size_t)want * sizeof *na);
        if (!na) {
            L->fail = tb_fail(err, TB_ENOMEM, "%s:%lld: out of memory", L->path, (long long)L->line);
            return NULL;
        }
        L->a = na;
        L->cap = want;
    }
    tb_lammps_atom *a = &L->a[L->n++];
    memset(a, 0, sizeof *a);
    a->line = L->line;
    a->species = -1;
    return a;
}

static int cmp_id(const void *A, const void *B)
{
    const tb_lammps_atom *a = A, *b = B;
    return (a->id > b->id) - (a->id < b->id);
}

/* Sorted by id, each id once. */
static int sort_ids(tb_lammps *L, tb_error *err)
{
    if (L->n > 1) qsort(L->a, (size_t)L->n, sizeof *L->a, cmp_id);   /* a is NULL for none */
    for (int64_t k = 1; k < L->n; k++)
        if (L->a[k].id == L->a[k - 1].id)
            return tb_fail(err, TB_EINVAL, "%s:%lld: atom id %lld given twice (also line %lld)", L->path,
                           (long long)L->a[k].line, (long long)L->a[k].id, (long long)L->a[k - 1].line);
    return TB_OK;
}

static tb_lammps_atom *find_id(tb_lammps *L, int64_t id)
{
    int64_t lo = 0, hi = L->n;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (L->a[mid].id < id) lo = mid + 1;
        else hi = mid;
    }
    return lo < L->n && L->a[lo].id == id ? &L->a[lo] : NULL;
}

/* ---- data files (read_data's format, atom_style sphere) --------------------- */

/* The keyword of a section line (text before #, trimmed) and its style
 * comment (after #). */
static void split_comment(char *text, char **style)
{
    char *hash = strchr(text, '#');
    *style = NULL;
    if (hash) {
        *hash = '\0';
        *style = hash + 1;
        while (**style == ' ' || **style == '\t') (*style)++;
        char *e = *style + strlen(*style);
        while (e > *style && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) *--e = '\0';
    }
    char *e = text + strlen(text);
    while (e > text && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) *--e = '\0';
}

static int parse_atom_line(tb_lammps *L, char **tok, int nt, tb_error *err)
{
    if (nt != 7 && nt != 10)
        return tb_fail(err, TB_EINVAL, "%s:%lld: Atoms: %d fields, expected 7 or 10 (atom_style sphere: "
                       "id type diameter density x y z [ix iy iz])%s", L->path, (long long)L->line, nt, cut(L));
    tb_lammps_atom *a = new_atom(L, err);
    if (!a) return L->fail;
    int rc = get_int(L, "atom id", tok[0], 1, INT64_MAX, &a->id, err);
    if (!rc) rc = get_int(L, "atom type", tok[1], 1, INT32_MAX, &a->type, err);
    if (!rc) rc = get_double(L, "diameter", tok[2], &a->d, err);
    if (!rc) rc = get_double(L, "density", tok[3], &a->density, err);
    static const char *const axis[3] = {"x", "y", "z"};
    for (int k = 0; k < 3 && !rc; k++) rc = get_double(L, axis[k], tok[4 + k], &a->x[k], err);
    for (int k = 7; k < nt && !rc; k++) {
        int64_t img;
        rc = get_int(L, "image flag", tok[k], INT32_MIN, INT32_MAX, &img, err);
    }
    if (!rc && !(a->d > 0.0))
        rc = tb_fail(err, TB_EINVAL, "%s:%lld: atom %lld: diameter %.10g: must be > 0 (a point particle "
                     "has no place in a granular drum)", L->path, (long long)L->line, (long long)a->id, a->d);
    if (!rc && !(a->density > 0.0))
        rc = tb_fail(err, TB_EINVAL, "%s:%lld: atom %lld: density %.10g: must be > 0", L->path,
                     (long long)L->line, (long long)a->id, a->density);
    return rc;
}

static int parse_velocity_line(tb_lammps *L, char **tok, int nt, tb_error *err)
{
    if (nt != 7)
        return tb_fail(err, TB_EINVAL, "%s:%lld: Velocities: %d fields, expected 7 (atom_style sphere: "
                       "id vx vy vz wx wy wz)%s", L->path, (long long)L->line, nt, cut(L));
    int64_t id = 0;
    int rc = get_int(L, "atom id", tok[0], 1, INT64_MAX, &id, err);
    tb_lammps_atom *a = rc ? NULL : find_id(L, id);
    if (!rc && !a)
        return tb_fail(err, TB_EINVAL, "%s:%lld: Velocities: atom id %lld is not in the Atoms section",
                       L->path, (long long)L->line, (long long)id);
    if (!rc && a->has_v)
        return tb_fail(err, TB_EINVAL, "%s:%lld: Velocities: atom id %lld given twice", L->path,
                       (long long)L->line, (long long)id);
    static const char *const name[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
    for (int k = 0; k < 6 && !rc; k++) rc = get_double(L, name[k], tok[1 + k], k < 3 ? &a->v[k] : &a->w[k - 3], err);
    if (!rc) a->has_v = 1;
    return rc;
}

static int parse_data(tb_lammps *L, tb_error *err)
{
    char *text, *tok[LMP_MAX_TOKENS];
    int got = read_line(L, &text, err);   /* the title line: read_data skips it */
    if (got < 0) return got;
    if (got == 0) return tb_fail(err, TB_EINVAL, "%s: empty file", L->path);
    int64_t natoms = -1, atoms_line = 0;
    char section[128] = "";
    int in_header = 1, seen_atoms = 0, seen_vel = 0;
    int64_t section_rows = 0, vel_rows = 0;
    for (;;) {
        got = read_line(L, &text, err);
        if (got < 0) return got;
        int at_end = got == 0;
        char *style = NULL;
        if (!at_end) split_comment(text, &style);
        char line_copy[128];
        snprintf(line_copy, sizeof line_copy, "%s", at_end ? "" : text);
        int nt = at_end ? 0 : tokens(text, tok);
        if (!at_end && nt == 0) continue;
        int keyword = at_end || !is_number(tok[0]);
        if (in_header && !keyword) {
            /* "N atoms", "N atom types", "lo hi xlo xhi", ...; others ignored */
            if (nt == 2 && !strcmp(tok[1], "atoms")) {
                int rc = get_int(L, "atoms", tok[0], 0, INT64_MAX, &natoms, err);
                if (rc) return rc;
                atoms_line = L->line;
            } else if (nt == 3 && !strcmp(tok[1], "atom") && !strcmp(tok[2], "types")) {
                int rc = get_int(L, "atom types", tok[0], 1, INT32_MAX, &L->ntypes, err);
                if (rc) return rc;
            } else if (nt == 4 && (!strcmp(tok[2], "xlo") || !strcmp(tok[2], "ylo") || !strcmp(tok[2], "zlo"))) {
                double lo, hi;
                int rc = get_double(L, tok[2], tok[0], &lo, err);
                if (!rc) rc = get_double(L, tok[3], tok[1], &hi, err);
                if (!rc && !(lo < hi))
                    rc = tb_fail(err, TB_EINVAL, "%s:%lld: %s %s: %g %g: lo must be below hi", L->path,
                                 (long long)L->line, tok[2], tok[3], lo, hi);
                if (rc) return rc;
            }
            continue;
        }
        if (keyword) {
            /* the end of the section before: its rows against the header */
            if (!strcmp(section, "Atoms")) {
                if (section_rows != natoms)
                    return tb_fail(err, TB_EINVAL, "%s:%lld: the Atoms section has %lld rows, the header "
                                   "(line %lld) says %lld atoms%s", L->path, (long long)L->line,
                                   (long long)section_rows, (long long)atoms_line, (long long)natoms,
                                   at_end ? " (the file is truncated?)" : "");
                int rc = sort_ids(L, err);
                if (rc) return rc;
            }
            if (!strcmp(section, "Velocities") && vel_rows != natoms)
                return tb_fail(err, TB_EINVAL, "%s:%lld: the Velocities section has %lld rows, the header "
                               "(line %lld) says %lld atoms%s", L->path, (long long)L->line,
                               (long long)vel_rows, (long long)atoms_line, (long long)natoms,
                               at_end ? " (the file is truncated?)" : "");
            if (at_end) break;
            in_header = 0;
            const char *name = line_copy;
            while (*name == ' ' || *name == '\t') name++;
            snprintf(section, sizeof section, "%s", name);
            if (!strcmp(section, "Atoms")) {
                if (seen_atoms++)
                    return tb_fail(err, TB_EINVAL, "%s:%lld: a second Atoms section", L->path, (long long)L->line);
                if (natoms < 0)
                    return tb_fail(err, TB_EINVAL, "%s:%lld: Atoms section, but no \"N atoms\" line in the "
                                   "header", L->path, (long long)L->line);
                if (style && *style && strcmp(style, "sphere"))
                    return tb_fail(err, TB_EINVAL, "%s:%lld: Atoms # %s: only atom_style sphere (id type "
                                   "diameter density x y z) is read", L->path, (long long)L->line, style);
            } else if (!strcmp(section, "Velocities")) {
                if (!seen_atoms)
                    return tb_fail(err, TB_EINVAL, "%s:%lld: Velocities before the Atoms section", L->path,
                                   (long long)L->line);
                if (seen_vel++)
                    return tb_fail(err, TB_EINVAL, "%s:%lld: a second Velocities section", L->path,
                                   (long long)L->line);
            }
            continue;
        }
        /* a row of the current section */
        if (!strcmp(section, "Atoms")) {
            section_rows++;
            int rc = parse_atom_line(L, tok, nt, err);
            if (rc) return rc;
        } else if (!strcmp(section, "Velocities")) {
            vel_rows++;
            int rc = parse_velocity_line(L, tok, nt, err);
            if (rc) return rc;
        } else if (!strcmp(section, "Atom Type Labels")) {
            int64_t t = 0;
            int rc = nt == 2 ? get_int(L, "atom type", tok[0], 1, INT32_MAX, &t, err)
                             : tb_fail(err, TB_EINVAL, "%s:%lld: Atom Type Labels: %d fields, expected 2 "
                                       "(type label)", L->path, (long long)L->line, nt);
            if (rc) return rc;
            if (t <= (int64_t)(sizeof L->labels / sizeof L->labels[0])) {
                snprintf(L->labels[t - 1], TB_NAME_MAX, "%s", tok[1]);
                if (t > L->nlabels) L->nlabels = (int)t;
            }
        }
        /* rows of other sections (Masses, Pair Coeffs, ...) are passed over */
    }
    if (!seen_atoms)
        return tb_fail(err, TB_EINVAL, "%s: no Atoms section (the file is truncated, or not a LAMMPS data "
                       "file?)", L->path);
    L->has_v = seen_vel;
    L->has_w = seen_vel;
    L->has_density = 1;
    if (L->ntypes > 0)
        for (int64_t k = 0; k < L->n; k++)
            if (L->a[k].type > L->ntypes)
                return tb_fail(err, TB_EINVAL, "%s:%lld: atom %lld has type %lld; the header declares %lld "
                               "atom types", L->path, (long long)L->a[k].line, (long long)L->a[k].id,
                               (long long)L->a[k].type, (long long)L->ntypes);
    return TB_OK;
}

/* ---- text dumps (dump custom, dump atom style columns) ------------------------ */

enum { C_ID, C_TYPE, C_D, C_R, C_X, C_Y, C_Z, C_XS, C_YS, C_ZS, C_VX, C_VY, C_VZ, C_WX, C_WY, C_WZ, C_N };

static int column_of(const char *name)
{
    static const char *const names[][2] = {
        {"id", NULL}, {"type", NULL}, {"diameter", NULL}, {"radius", NULL}, {"x", "xu"}, {"y", "yu"},
        {"z", "zu"}, {"xs", "xsu"}, {"ys", "ysu"}, {"zs", "zsu"}, {"vx", NULL}, {"vy", NULL}, {"vz", NULL},
        {"omegax", NULL}, {"omegay", NULL}, {"omegaz", NULL}};
    for (int c = 0; c < C_N; c++)
        if (!strcmp(name, names[c][0]) || (names[c][1] && !strcmp(name, names[c][1]))) return c;
    return -1;
}

/* Reads every snapshot; keeps the one with `want` timestep (or the last
 * when want < 0). A snapshot cut short is an error, not skipped. */
static int parse_dump(tb_lammps *L, int64_t want, tb_error *err)
{
    char *text, *tok[LMP_MAX_TOKENS];
    int64_t timestep = -1, natoms = -1, found = 0;
    double box[3][2] = {{0, 1}, {0, 1}, {0, 1}};
    int triclinic = 0, got, skipping = 0;
    while ((got = read_line(L, &text, err)) > 0) {
        char *s = text;
        while (*s == ' ' || *s == '\t') s++;
        if (!*s || *s == '\r') continue;
        if (strncmp(s, "ITEM:", 5) && skipping) continue;
        skipping = 0;
        if (strncmp(s, "ITEM:", 5))
            return tb_fail(err, TB_EINVAL, "%s:%lld: \"ITEM:\" expected, got \"%.40s\" (more rows than the "
                           "snapshot's NUMBER OF ATOMS?)", L->path, (long long)L->line, s);
        s += 5;
        while (*s == ' ') s++;
        if (!strncmp(s, "TIMESTEP", 8)) {
            if ((got = read_line(L, &text, err)) <= 0) break;
            int nt = tokens(text, tok);
            int rc = nt == 1 ? get_int(L, "TIMESTEP", tok[0], 0, INT64_MAX, &timestep, err)
                             : tb_fail(err, TB_EINVAL, "%s:%lld: TIMESTEP: one integer expected", L->path,
                                       (long long)L->line);
            if (rc) return rc;
            natoms = -1;
        } else if (!strncmp(s, "NUMBER OF ATOMS", 15)) {
            if ((got = read_line(L, &text, err)) <= 0) break;
            int nt = tokens(text, tok);
            int rc = nt == 1 ? get_int(L, "NUMBER OF ATOMS", tok[0], 0, INT64_MAX, &natoms, err)
                             : tb_fail(err, TB_EINVAL, "%s:%lld: NUMBER OF ATOMS: one integer expected",
                                       L->path, (long long)L->line);
            if (rc) return rc;
        } else if (!strncmp(s, "BOX BOUNDS", 10)) {
            triclinic = strstr(s, "xy") != NULL;
            for (int k = 0; k < 3; k++) {
                if ((got = read_line(L, &text, err)) <= 0) break;
                int nt = tokens(text, tok);
                if (nt != 2 + triclinic)
                    return tb_fail(err, TB_EINVAL, "%s:%lld: BOX BOUNDS: %d numbers, expected %d", L->path,
                                   (long long)L->line, nt, 2 + triclinic);
                int rc = get_double(L, "BOX BOUNDS", tok[0], &box[k][0], err);
                if (!rc) rc = get_double(L, "BOX BOUNDS", tok[1], &box[k][1], err);
                if (rc) return rc;
            }
            if (got <= 0) break;
        } else if (!strncmp(s, "ATOMS", 5)) {
            if (natoms < 0)
                return tb_fail(err, TB_EINVAL, "%s:%lld: ITEM: ATOMS before ITEM: NUMBER OF ATOMS", L->path,
                               (long long)L->line);
            int col[C_N];
            for (int c = 0; c < C_N; c++) col[c] = -1;
            int nc = tokens(s + 5, tok);
            if (nc > LMP_MAX_TOKENS)
                return tb_fail(err, TB_EINVAL, "%s:%lld: more than %d columns", L->path, (long long)L->line,
                               LMP_MAX_TOKENS);
            for (int k = 0; k < nc; k++) {
                int c = column_of(tok[k]);
                if (c >= 0 && col[c] < 0) col[c] = k;
            }
            int pos_scaled = col[C_X] < 0 && col[C_XS] >= 0;
            int cx = pos_scaled ? C_XS : C_X;
            if (col[C_ID] < 0 || col[C_TYPE] < 0 || (col[C_D] < 0 && col[C_R] < 0) || col[cx] < 0 ||
                col[cx + 1] < 0 || col[cx + 2] < 0)
                return tb_fail(err, TB_EINVAL, "%s:%lld: ITEM: ATOMS needs the columns id, type, diameter "
                               "or radius, and x y z (or xu yu zu, xs ys zs): dump custom ... id type "
                               "diameter x y z vx vy vz omegax omegay omegaz", L->path, (long long)L->line);
            if (pos_scaled && triclinic)
                return tb_fail(err, TB_EINVAL, "%s:%lld: scaled coordinates in a triclinic box: dump x y z "
                               "instead", L->path, (long long)L->line);
            int has_v = col[C_VX] >= 0 && col[C_VY] >= 0 && col[C_VZ] >= 0;
            int has_w = col[C_WX] >= 0 && col[C_WY] >= 0 && col[C_WZ] >= 0;
            int keep = want < 0 || timestep == want;
            if (keep) {
                L->n = 0;
                L->has_v = has_v;
                L->has_w = has_w;
                L->timestep = timestep;
                found++;
            }
            for (int64_t r = 0; r < natoms; r++) {
                if ((got = read_line(L, &text, err)) < 0) return got;
                if (got == 0)
                    return tb_fail(err, TB_EINVAL, "%s: the snapshot at timestep %lld ends after %lld of its "
                                   "%lld atoms (the file is truncated?)", L->path, (long long)timestep,
                                   (long long)r, (long long)natoms);
                int nt = tokens(text, tok);
                if (nt != nc)
                    return tb_fail(err, TB_EINVAL, "%s:%lld: %d fields, ITEM: ATOMS names %d%s", L->path,
                                   (long long)L->line, nt, nc, cut(L));
                if (!keep) continue;
                tb_lammps_atom *a = new_atom(L, err);
                if (!a) return L->fail;
                int rc = get_int(L, "id", tok[col[C_ID]], 1, INT64_MAX, &a->id, err);
                if (!rc) rc = get_int(L, "type", tok[col[C_TYPE]], 1, INT32_MAX, &a->type, err);
                if (!rc && col[C_D] >= 0) rc = get_double(L, "diameter", tok[col[C_D]], &a->d, err);
                else if (!rc) {
                    rc = get_double(L, "radius", tok[col[C_R]], &a->d, err);
                    a->d *= 2.0;
                }
                for (int k = 0; k < 3 && !rc; k++) {
                    rc = get_double(L, "position", tok[col[cx + k]], &a->x[k], err);
                    if (pos_scaled) a->x[k] = box[k][0] + a->x[k] * (box[k][1] - box[k][0]);
                }
                for (int k = 0; k < 3 && !rc && has_v; k++)
                    rc = get_double(L, "velocity", tok[col[C_VX + k]], &a->v[k], err);
                for (int k = 0; k < 3 && !rc && has_w; k++)
                    rc = get_double(L, "omega", tok[col[C_WX + k]], &a->w[k], err);
                if (!rc && !(a->d > 0.0 && isfinite(a->d)))
                    rc = tb_fail(err, TB_EINVAL, "%s:%lld: atom %lld: diameter %.10g: must be > 0", L->path,
                                 (long long)L->line, (long long)a->id, a->d);
                if (rc) return rc;
                a->has_v = has_v;
            }
            if (keep) {
                int rc = sort_ids(L, err);
                if (rc) return rc;
            }
            natoms = -1;
        } else {
            /* ITEM: UNITS, TIME, ...: their lines are passed over */
            skipping = 1;
        }
    }
    if (got < 0) return got;
    if (!found) {
        if (want >= 0)
            return tb_fail(err, TB_EINVAL, "%s: no snapshot at timestep %lld", L->path, (long long)want);
        return tb_fail(err, TB_EINVAL, "%s: no ITEM: ATOMS snapshot (the file is truncated?)", L->path);
    }
    return TB_OK;
}

int tb_lammps_read(const char *path, int64_t timestep, tb_lammps *L, tb_error *err)
{
    memset(L, 0, sizeof *L);
    L->path = path;
    L->timestep = -1;
    L->f = fopen(path, "r");
    struct stat st;
    int rc = TB_OK;
    if (!L->f) rc = tb_fail(err, TB_EIO, "%s: cannot open: %s", path, strerror(errno));
    else if (fstat(fileno(L->f), &st) || !S_ISREG(st.st_mode))
        rc = tb_fail(err, TB_EINVAL, "%s: not a regular file", path);
    else L->most = st.st_size / LMP_MIN_ROW + 1;
    if (!rc && !(L->buf = malloc(LMP_MAX_LINE + 1))) rc = tb_fail(err, TB_ENOMEM, "out of memory");
    if (!rc) {
        /* LAMMPS writes .gz and .zst dumps and data files: named, not
         * misread as text */
        unsigned char magic[4] = {0};
        size_t got = fread(magic, 1, sizeof magic, L->f);
        if ((got >= 2 && magic[0] == 0x1f && magic[1] == 0x8b) ||
            (got == 4 && magic[0] == 0x28 && magic[1] == 0xb5 && magic[2] == 0x2f && magic[3] == 0xfd))
            rc = tb_fail(err, TB_EINVAL, "%s: %s-compressed: decompress it first (%s)", path,
                         magic[0] == 0x1f ? "gzip" : "zstd", magic[0] == 0x1f ? "gunzip" : "unzstd");
        rewind(L->f);
    }
    if (!rc) {
        /* a dump begins with "ITEM:"; a data file with its title line */
        int ch;
        while ((ch = getc(L->f)) == ' ' || ch == '\t' || ch == '\n' || ch == '\r') {}
        int dump = ch == 'I';
        rewind(L->f);
        rc = dump ? parse_dump(L, timestep, err) : parse_data(L, err);
        if (!rc && !dump && timestep >= 0)
            rc = tb_fail(err, TB_EINVAL, "%s: a timestep is asked for, but this is a data file, not a dump",
                         path);
    }
    if (L->f) fclose(L->f);
    L->f = NULL;
    free(L->buf);
    L->buf = NULL;
    if (!rc && L->n == 0) rc = tb_fail(err, TB_EINVAL, "%s: no atoms: an empty drum", path);
    if (rc) tb_lammps_free(L);
    return rc;
}

void tb_lammps_free(tb_lammps *L)
{
    free(L->a);
    free(L->buf);
    L->a = NULL;
    L->buf = NULL;
    L->n = L->cap = 0;
}

/* ---- types, overlaps, the CSV --------------------------------------------------- */

typedef struct type_map {
    int64_t type[TB_MAX_SPECIES * 4];
    int species[TB_MAX_SPECIES * 4];
    int n;
} type_map;

static int parse_types(const char *arg, const tb_scene *sc, type_map *m)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", arg);
    m->n = 0;
    for (char *p = strtok(buf, ","); p; p = strtok(NULL, ",")) {
        char *eq = strchr(p, '=');
        if (!eq) return 0;
        *eq = '\0';
        char *end;
        errno = 0;
        long long t = strtoll(p, &end, 10);
        int c = tb_scene_species_index(sc, eq + 1);
        if (end == p || *end || errno || t < 1 || t > INT32_MAX || c < 0 ||
            m->n == (int)(sizeof m->type / sizeof m->type[0]))
            return 0;
        m->type[m->n] = t;
        m->species[m->n++] = c;
    }
    return m->n > 0;
}

static void species_list(const tb_scene *sc, char *out, size_t len)
{
    out[0] = '\0';
    for (int c = 0; c < sc->nspecies; c++) {
        size_t u = strlen(out);
        snprintf(out + u, len - u, "%s%s", c ? ", " : "", sc->species[c].name);
    }
}

/* --types first, then the file's Atom Type Labels, then type k = the
 * scene's k-th species. */
static int map_types(tb_lammps *L, const tb_scene *sc, const type_map *m, tb_error *err)
{
    char names[TB_MAX_SPECIES * (TB_NAME_MAX + 2)];
    species_list(sc, names, sizeof names);
    for (int64_t k = 0; k < L->n; k++) {
        tb_lammps_atom *a = &L->a[k];
        int c = -1;
        for (int j = 0; j < m->n && c < 0; j++)
            if (m->type[j] == a->type) c = m->species[j];
        if (c < 0 && m->n == 0 && a->type <= L->nlabels && L->labels[a->type - 1][0]) {
            c = tb_scene_species_index(sc, L->labels[a->type - 1]);
            if (c < 0)
                return tb_fail(err, TB_EINVAL, "%s:%lld: atom %lld: type %lld is labelled \"%s\", not a "
                               "species of %s (%s): give --types", L->path, (long long)a->line,
                               (long long)a->id, (long long)a->type, L->labels[a->type - 1], sc->path, names);
        }
        if (c < 0 && m->n == 0 && a->type <= sc->nspecies) c = (int)a->type - 1;
        if (c < 0)
            return tb_fail(err, TB_EINVAL, "%s:%lld: atom %lld: unknown type %lld: %s maps types to its "
                           "species %s%s", L->path, (long long)a->line, (long long)a->id,
                           (long long)a->type, sc->path, names,
                           m->n ? " as --types says" : " as types 1.. in order; give --types T=NAME,...");
        a->species = c;
    }
    return TB_OK;
}

enum { OV_KEEP, OV_DROP, OV_REFUSE };

typedef struct overlap_of { double wall, plate0, plateL; int outside; } overlap_of;

static overlap_of overlaps(const tb_scene *sc, const tb_lammps_atom *a)
{
    double R = 0.5 * sc->diameter, L = sc->length, r = 0.5 * a->d;
    double rho = sqrt(a->x[0] * a->x[0] + a->x[1] * a->x[1]), z = a->x[2];
    overlap_of o = {rho + r - R, r - z, z + r - L, rho > R || z < 0.0 || z > L};
    return o;
}

static int overlapping(const overlap_of *o) { return o->outside || o->wall > 0.0 || o->plate0 > 0.0 || o->plateL > 0.0; }

/* beyond what init accepts (fill.c): the centre outside, or pressed deeper
 * than TB_FILL_BOUNDARY_OVERLAP d */
static int too_deep(const overlap_of *o, double d)
{
    double deep = TB_FILL_BOUNDARY_OVERLAP * d;
    return o->outside || o->wall > deep || o->plate0 > deep || o->plateL > deep;
}

static void list_ids(FILE *out, const tb_lammps *L, const char *mark, int64_t count)
{
    int64_t shown = 0;
    fprintf(out, "  ids:");
    for (int64_t k = 0; k < L->n && shown < LMP_LIST_IDS; k++)
        if (mark[k]) {
            fprintf(out, " %lld", (long long)L->a[k].id);
            shown++;
        }
    if (count > shown) fprintf(out, " ... and %lld more", (long long)(count - shown));
    fputc('\n', out);
}

/* Reports the particles overlapping the boundaries; marks those dropped
 * in drop[]. TB_EINVAL when the mode refuses them. */
static int check_overlaps(const tb_lammps *L, const tb_scene *sc, int mode, char *drop, int64_t *ndrop,
                          tb_error *err)
{
    char *over = calloc((size_t)(L->n ? L->n : 1), 1), *deep = calloc((size_t)(L->n ? L->n : 1), 1);
    if (!over || !deep) {
        free(over);
        free(deep);
        return tb_fail(err, TB_ENOMEM, "%s: out of memory", L->path);
    }
    int64_t nover = 0, ndeep = 0, nwall = 0, n0 = 0, nL = 0, nout = 0;
    double worst = 0.0;
    for (int64_t k = 0; k < L->n; k++) {
        overlap_of o = overlaps(sc, &L->a[k]);
        if (!overlapping(&o)) continue;
        over[k] = 1;
        nover++;
        nwall += o.wall > 0.0;
        n0 += o.plate0 > 0.0;
        nL += o.plateL > 0.0;
        nout += o.outside;
        worst = fmax(worst, fmax(o.wall, fmax(o.plate0, o.plateL)) / L->a[k].d);
        if (too_deep(&o, L->a[k].d)) { deep[k] = 1; ndeep++; }
    }
    int rc = TB_OK;
    *ndrop = 0;
    FILE *out = mode == OV_KEEP && ndeep == 0 ? stdout : stderr;
    if (nover) {
        fprintf(out, "%s: %lld particle(s) overlap the drum's boundaries (drum diameter %.10g, length "
                "%.10g): curved wall %lld, end plate z = 0 %lld, end plate z = L %lld, centre outside "
                "%lld; the largest overlap is %.4g of a diameter\n", L->path, (long long)nover,
                sc->diameter, sc->length, (long long)nwall, (long long)n0, (long long)nL,
                (long long)nout, worst);
        list_ids(out, L, over, nover);
    } else {
        printf("%s: no particle overlaps the drum's curved wall or end plates\n", L->path);
    }
    if (mode == OV_DROP) {
        memcpy(drop, over, (size_t)L->n);
        *ndrop = nover;
        if (nover) printf("dropped the %lld overlapping particle(s) (--overlap drop)\n", (long long)nover);
    } else if (mode == OV_REFUSE && nover) {
        rc = tb_fail(err, TB_EINVAL, "%s: %lld particle(s) overlap the drum's boundaries (--overlap "
                     "refuse); --overlap drop leaves them out", L->path, (long long)nover);
    } else if (ndeep) {
        fprintf(stderr, "%s: %lld of them lie beyond what tumbler init accepts (centre outside the "
                "drum, or an overlap above %.0f%% of the diameter)\n", L->path, (long long)ndeep,
                100.0 * TB_FILL_BOUNDARY_OVERLAP);
        list_ids(stderr, L, deep, ndeep);
        rc = tb_fail(err, TB_EINVAL, "%s: %lld particle(s) outside the drum or pressed into a boundary "
                     "by more than 10%% of their diameter; --overlap drop leaves out every overlapping "
                     "particle", L->path, (long long)ndeep);
    }
    free(over);
    free(deep);
    return rc;
}

static int write_csv(const char *path, const tb_lammps *L, const tb_scene *sc, const char *drop,
                     tb_error *err)
{
    int fd = tb_create_exclusive(path);
    FILE *out = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!out) {
        int e = errno;
        if (fd >= 0) close(fd);
        return tb_fail(err, TB_EIO, "%s: cannot write: %s", path, strerror(e));
    }
    fprintf(out, "species,d,x,y,z,vx,vy,vz,wx,wy,wz\n");
    for (int64_t k = 0; k < L->n; k++) {
        const tb_lammps_atom *a = &L->a[k];
        if (drop[k]) continue;
        fprintf(out, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                sc->species[a->species].name, a->d, a->x[0], a->x[1], a->x[2], a->v[0], a->v[1], a->v[2],
                a->w[0], a->w[1], a->w[2]);
    }
    int bad = ferror(out);
    if (fclose(out) || bad) {
        unlink(path);
        return tb_fail(err, TB_EIO, "%s: write failed: %s", path, strerror(errno));
    }
    return TB_OK;
}

/* Reads the CSV back as tumbler init will (tb_fill): whatever it refuses
 * (coincident particles, ...) is refused here, with the atom named. */
static int check_as_init(const char *csv, const tb_lammps *L, const tb_scene *sc, const char *drop,
                         tb_error *err)
{
    tb_scene *c = malloc(sizeof *c);
    if (!c) return tb_fail(err, TB_ENOMEM, "out of memory");
    *c = *sc;
    c->lattice_density = 0.0;
    snprintf(c->particles_csv, sizeof c->particles_csv, "%s", csv);
    tb_sim s;
    memset(&s, 0, sizeof s);
    int rc = tb_fill(&s, c, err);
    tb_sim_free(&s);
    free(c);
    if (rc) {
        /* "CSV:LINE: ...": name the atom on that line (line 1 is the header) */
        size_t pl = strlen(csv);
        long line = 0;
        if (!strncmp(err->msg, csv, pl) && err->msg[pl] == ':') line = strtol(err->msg + pl + 1, NULL, 10);
        int64_t row = 0;
        for (int64_t k = 0; k < L->n && line > 1; k++) {
            if (drop[k]) continue;
            if (++row == line - 1) {
                char msg[2 * sizeof err->msg];
                snprintf(msg, sizeof msg, "%s (the CSV's line %ld is atom %lld, %s:%lld)", err->msg, line,
                         (long long)L->a[k].id, L->path, (long long)L->a[k].line);
                memcpy(err->msg, msg, sizeof err->msg - 1);
                err->msg[sizeof err->msg - 1] = '\0';
                break;
            }
        }
    }
    return rc;
}

static const char *usage =
    "usage: tumbler import-lammps FILE --scene SCENE -o FILL.csv [--types T=NAME,...]\n"
    "                             [--overlap keep|drop|refuse] [--timestep T]\n"
    "Converts a LAMMPS data file (atom_style sphere: Atoms, Velocities) or a text\n"
    "dump (dump custom with id type diameter|radius x y z [vx vy vz omegax omegay\n"
    "omegaz]) into the scene's [fill] particles CSV, exactly (%.17g), in atom id\n"
    "order. Coordinates are tumbler's: the drum's axis is z through x = y = 0, the\n"
    "end plates z = 0 and z = L of the scene. Masses are d^3 whatever the density.\n"
    "  --types T=NAME,...  map LAMMPS types to the scene's species (default: the\n"
    "                 file's Atom Type Labels, else type k = the scene's k-th species)\n"
    "  --overlap MODE particles overlapping the curved wall or an end plate are\n"
    "                 reported (count, ids); keep (default): kept unless one is\n"
    "                 beyond what init accepts (centre outside, overlap > 10% of d),\n"
    "                 which is refused; drop: left out; refuse: any overlap refused\n"
    "  --timestep T   of a dump: the snapshot at timestep T (default: the last)\n"
    "The CSV written is read back as tumbler init reads it. Exit status: 0, 1\n"
    "usage, 2 bad input (the message names file and line), 3 I/O error.\n";

int tb_cli_import_lammps(int argc, char **argv)
{
    for (int a = 0; a < argc; a++)
        if (!strcmp(argv[a], "--help") || !strcmp(argv[a], "-h")) { fputs(usage, stdout); return 0; }
    const char *file = NULL, *scene_path = NULL, *out = NULL, *types = NULL;
    int mode = OV_KEEP;
    int64_t want = -1;
    for (int a = 0; a < argc; a++) {
        const char *opt = argv[a];
        if (opt[0] != '-' || !opt[1]) {
            if (file) { fprintf(stderr, "tumbler import-lammps: one input file only\n%s", usage); return 1; }
            file = opt;
            continue;
        }
        if (a + 1 >= argc) { fprintf(stderr, "tumbler import-lammps: %s needs a value\n%s", opt, usage); return 1; }
        const char *val = argv[++a];
        if (!strcmp(opt, "--scene")) scene_path = val;
        else if (!strcmp(opt, "-o")) out = val;
        else if (!strcmp(opt, "--types")) types = val;
        else if (!strcmp(opt, "--overlap")) {
            if (!strcmp(val, "keep")) mode = OV_KEEP;
            else if (!strcmp(val, "drop")) mode = OV_DROP;
            else if (!strcmp(val, "refuse")) mode = OV_REFUSE;
            else { fprintf(stderr, "tumbler import-lammps: --overlap: keep, drop or refuse, got %s\n", val); return 1; }
        } else if (!strcmp(opt, "--timestep")) {
            char *end;
            errno = 0;
            long long t = strtoll(val, &end, 10);
            if (end == val || *end || errno || t < 0) {
                fprintf(stderr, "tumbler import-lammps: --timestep needs an integer >= 0, got %s\n", val);
                return 1;
            }
            want = t;
        } else {
            fprintf(stderr, "tumbler import-lammps: unknown option %s\n%s", opt, usage);
            return 1;
        }
    }
    if (!file || !scene_path || !out) { fputs(usage, stderr); return 1; }

    tb_error err = {{0}};
    tb_scene *sc = malloc(sizeof *sc);
    tb_lammps L;
    memset(&L, 0, sizeof L);
    char *drop = NULL;
    int rc = sc ? tb_scene_load(scene_path, sc, &err) : tb_fail(&err, TB_ENOMEM, "out of memory");
    type_map m = {.n = 0};
    if (!rc && types && !parse_types(types, sc, &m)) {
        char names[TB_MAX_SPECIES * (TB_NAME_MAX + 2)];
        species_list(sc, names, sizeof names);
        fprintf(stderr, "tumbler import-lammps: --types: T=NAME,... with T >= 1 and NAME a species of %s "
                "(%s), got %s\n", scene_path, names, types);
        free(sc);
        return 1;
    }
    if (!rc) rc = tb_lammps_read(file, want, &L, &err);
    if (!rc) rc = map_types(&L, sc, &m, &err);
    if (!rc) {
        drop = calloc((size_t)L.n, 1);
        if (!drop) rc = tb_fail(&err, TB_ENOMEM, "out of memory");
    }
    int64_t ndrop = 0;
    if (!rc) {
        int64_t count[TB_MAX_SPECIES] = {0}, odd_size = 0, odd_density = 0;
        for (int64_t k = 0; k < L.n; k++) {
            const tb_lammps_atom *a = &L.a[k];
            const tb_species *sp = &sc->species[a->species];
            count[a->species]++;
            if (a->d > sp->diameter * (1 + 1e-12) || a->d < (sp->diameter - sp->spread) * (1 - 1e-12)) odd_size++;
            if (L.has_density && fabs(a->density - 6.0 / M_PI) > 1e-9 * (6.0 / M_PI)) odd_density++;
        }
        printf("%s: %lld atoms%s", file, (long long)L.n, L.timestep >= 0 ? " (dump" : "");
        if (L.timestep >= 0) printf(", timestep %lld)", (long long)L.timestep);
        for (int c = 0; c < sc->nspecies; c++) printf("  %s %lld", sc->species[c].name, (long long)count[c]);
        printf("; velocities %s, angular velocities %s\n", L.has_v ? "read" : "none (zero)",
               L.has_w ? "read" : "none (zero)");
        if (odd_size)
            fprintf(stderr, "tumbler import-lammps: note: %lld particle(s) have a diameter outside their "
                    "species' range [d - spread, d] of %s (init's time-step limits follow the particles)\n",
                    (long long)odd_size, scene_path);
        if (odd_density)
            fprintf(stderr, "tumbler import-lammps: note: %lld particle(s) have a density other than 6/pi: "
                    "tumbler's mass is d^3 whatever the file says\n", (long long)odd_density);
        rc = check_overlaps(&L, sc, mode, drop, &ndrop, &err);
    }
    if (!rc && ndrop == L.n) rc = tb_fail(&err, TB_EINVAL, "%s: every particle was dropped: an empty drum", file);
    if (!rc) rc = write_csv(out, &L, sc, drop, &err);
    if (!rc) {
        rc = check_as_init(out, &L, sc, drop, &err);
        if (rc) unlink(out);
    }
    if (!rc) printf("wrote %s: %lld particles\n", out, (long long)(L.n - ndrop));
    free(drop);
    tb_lammps_free(&L);
    free(sc);
    if (rc) fprintf(stderr, "tumbler: %s\n", err.msg);
    return rc == TB_OK ? 0 : rc == TB_EINVAL ? 2 : 3;
}
