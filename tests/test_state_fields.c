/* The state table (engine/state/state_fields.c) is the one source of the
 * checkpoint and of the state hash. Everything here iterates over the
 * table, so a new row is tested without touching this file:
 * - every row round-trips write -> read bit for bit, also after its value
 *   is perturbed (a writer or reader that skipped a row, or put it in the
 *   wrong place, fails), or the perturbed value is refused naming the row;
 * - perturbing any one row's data changes the state hash, and restoring it
 *   gives the hash back; derived data (dcontact, masses, diagnostics, pairs
 *   with u = 0) does not enter it;
 * - the datasets of a written checkpoint are exactly the table's (besides
 *   ckpt_output.c's /diagnostics and /output), and its root attributes the
 *   table's plus the documented descriptive ones, with and without the
 *   optional tables;
 * - the hashes of two fixture states are the ones the code before the
 *   table gave (the table's order is the hash's). */
#include <dirent.h>
#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "checkpoint.h"
#include "h5zstd.h"
#include "pairlist.h"
#include "sim.h"
#include "state_fields.h"
#include "state_hash.h"

/* as in test_checkpoint.c: HDF5 1.10.8 leaks on the error paths some
 * refusals take */
const char *__lsan_default_suppressions(void) __attribute__((used));
const char *__lsan_default_suppressions(void)
{
    return "leak:H5C_protect\nleak:libhdf5_serial.so\nleak:libhdf5.so\n";
}

/* ------------------------------------------------------------- fixtures */

static uint64_t mix(uint64_t *x)  /* splitmix64 */
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double uni(uint64_t *x) { return (double)(mix(x) >> 11) * 0x1.0p-53; }

static tb_vec3 rvec(uint64_t *x, double scale)
{
    return (tb_vec3){scale * (2 * uni(x) - 1), scale * (2 * uni(x) - 1), scale * (2 * uni(x) - 1)};
}

/* rough: a rough wall, rough plates and a kept history (every table);
 * otherwise smooth walls and k_g = 0 (none of the optional ones) */
static tb_scene make_scene(int rough)
{
    tb_scene sc;
    memset(&sc, 0, sizeof sc);
    strcpy(sc.path, "test_state_fields.scene");
    sc.length = 24.0;
    sc.diameter = 16.0;
    sc.omega = 0.2;
    sc.gravity = 5.0;
    sc.wall_rough = rough;
    sc.end_plates_rough = rough;
    sc.kn = 1000.0;
    sc.gamma_n = 5.0;
    sc.kg = rough ? 500.0 : 0.0;
    sc.history_reset = 0.1;
    sc.nspecies = 2;
    const char *names[2] = {"b", "s"};
    const double d[2] = {2.0 * 1.122462048309373, 1.122462048309373};
    const double g[2] = {10.0, 2.0}, mu[2] = {0.5, 0.1};
    for (int c = 0; c < 2; c++) {
        strcpy(sc.species[c].name, names[c]);
        sc.species[c].diameter = d[c];
        sc.species[c].spread = 0.2;
        sc.species[c].gamma_s = g[c];
        sc.species[c].mu = mu[c];
        sc.species[c].volume_share = 0.5;
    }
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
            sc.gamma_s_pair[a][b] = g[a] < g[b] ? g[a] : g[b];
            sc.mu_pair[a][b] = mu[a] < mu[b] ? mu[a] : mu[b];
        }
    sc.lattice_density = 0.25;
    sc.seed = 7;
    sc.initial_speed = 0.5;
    sc.grow_time = 2.0;
    sc.dt = 0.005;
    sc.revolutions = 6;
    return sc;
}

/* n particles, every value pseudo-random and none the default a fresh
 * tb_sim_create gives; a history of about 3 n pairs, every fifth u zero */
static void make_sim(tb_sim *s, const tb_scene *sc, int64_t n, uint64_t seed)
{
    tb_error err;
    if (tb_sim_create(s, sc, n, &err)) {
        fprintf(stderr, "tb_sim_create: %s\n", err.msg);
        exit(2);
    }
    uint64_t x = seed;
    for (int64_t p = 0; p < n; p++) {
        s->id[p] = (int32_t)p;
        s->species[p] = (int32_t)(p % 2);
        s->diameter[p] = sc->species[s->species[p]].diameter - 0.2 * uni(&x);
        s->dcontact[p] = s->diameter[p];
        s->pos[p] = rvec(&x, 7.0);
        s->vel[p] = rvec(&x, 0.5);
        s->omega[p] = rvec(&x, 1.0);
        s->force[p] = rvec(&x, 100.0);
        s->torque[p] = rvec(&x, 10.0);
        if (s->wall_u) s->wall_u[p] = rvec(&x, 0.05);
        if (s->plate_u[0]) s->plate_u[0][p] = rvec(&x, 0.05);
        if (s->plate_u[1]) s->plate_u[1][p] = rvec(&x, 0.05);
    }
    tb_sim_set_masses(s);
    s->step = 1234;
    s->grow_scale0 = 0.7;
    s->grow_steps = 400;
    for (int k = 0; k < 4; k++) s->rng[k] = mix(&x);
    if (s->has_history) {
        int64_t cap = 3 * n;
        if (tb_pairlist_reserve(&s->pairs, cap, 1)) exit(2);
        int64_t k = 0;
        for (int64_t i = 0; i < n; i++)
            for (int64_t j = i + 1; j < n && j <= i + 3; j++, k++) {
                s->pairs.i[k] = (int32_t)i;
                s->pairs.j[k] = (int32_t)j;
                s->pairs.u[k] = (k % 5 == 0) ? (tb_vec3){0, 0, 0} : rvec(&x, 0.05);
            }
        s->pairs.n = k;
    }
}

/* ------------------------------------------------------------- helpers */

static char tmproot[256];

static void rm_tree(const char *path)
{
    DIR *d = opendir(path);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
            char p[1024];
            snprintf(p, sizeof p, "%s/%s", path, e->d_name);
            rm_tree(p);
        }
        closedir(d);
        rmdir(path);
    } else {
        unlink(path);
    }
}

static unsigned char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long l = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = l > 0 ? malloc((size_t)l) : NULL;
    if (b && fread(b, 1, (size_t)l, f) != (size_t)l) { free(b); b = NULL; }
    fclose(f);
    *len = b ? (size_t)l : 0;
    return b;
}

/* Writes s as a checkpoint under a fresh run folder `name`; its path in
 * path[]. */
static int write_ckpt(const tb_sim *s, const char *name, char *path, size_t len, tb_error *err)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/%s", tmproot, name);
    mkdir(dir, 0777);
    return tb_checkpoint_write(s, dir, path, len, err);
}

/* Writes s (the writer reads it back first, through the reader) and reads
 * the file back into r; TB_OK, or the first error with its message in err. */
static int round_trip(const tb_sim *s, const tb_scene *sc, const char *name, tb_sim *r, tb_error *err)
{
    char path[1024];
    memset(r, 0, sizeof *r);
    int rc = write_ckpt(s, name, path, sizeof path, err);
    if (rc) return rc;
    size_t len;
    unsigned char *img = slurp(path, &len);
    CHECK(img != NULL, "cannot read %s back", path);
    if (!img) return TB_EIO;
    rc = tb_checkpoint_read_image(r, img, len, path, sc, err);
    free(img);
    return rc;
}

/* The index of the first kept history entry (-1: none). */
static int64_t first_kept(const tb_sim *s)
{
    for (int64_t k = 0; s->pairs.u && k < s->pairs.n; k++)
        if (tb_state_pair_kept(&s->pairs.u[k])) return k;
    return -1;
}

/* Changes row f of s to another value that a checkpoint may hold, undone
 * by `undo` (1: an element was changed). COUNT and SCENE rows (the shape
 * and the scene) are perturbed for the hash only, by the caller. */
typedef struct { unsigned char bytes[64]; void *at; size_t len; } undo_t;

static void save(undo_t *u, void *at, size_t len)
{
    u->at = at;
    u->len = len;
    memcpy(u->bytes, at, len);
}

static void restore(const undo_t *u)
{
    memcpy(u->at, u->bytes, u->len);
}

static int perturb(tb_sim *s, const tb_state_field *f, undo_t *u)
{
    if (f->kind == TB_SF_PAIRS) {
        int64_t k = first_kept(s);
        if (k < 0) return 0;
        save(u, &s->pairs.u[k], sizeof(tb_vec3));
        s->pairs.u[k].y = nextafter(s->pairs.u[k].y, INFINITY);
        return 1;
    }
    if (f->kind != TB_SF_SCALAR && f->kind != TB_SF_PARTICLES) return 0;
    if (!tb_sf_present(s, f) || tb_sf_bytes(s, f) == 0) return 0;
    unsigned char *base = tb_sf_data_mut(s, f);
    size_t es = tb_sf_type_size(f->type);
    /* an element in the middle of the data (of the last row for a table) */
    size_t at = f->kind == TB_SF_PARTICLES ? (size_t)(s->n - 1) * tb_sf_width(f) * es : 0;
    if (f->kind == TB_SF_PARTICLES && f->type == TB_SF_I32) {
        /* ids and codes: swap the first and the last row (a permutation
         * stays one, a code stays in range); they differ in the fixture */
        int32_t *v = (int32_t *)base;
        int32_t t = v[0];
        v[0] = v[s->n - 1];
        v[s->n - 1] = t;
        return 2;   /* undone by swapping again */
    }
    save(u, base + at, es);
    if (f->type == TB_SF_F64) {
        double v;
        memcpy(&v, base + at, es);
        v = nextafter(v, INFINITY);
        memcpy(base + at, &v, es);
    } else if (f->type == TB_SF_I64) {
        int64_t v;
        memcpy(&v, base + at, es);
        v++;
        memcpy(base + at, &v, es);
    } else {
        base[at] ^= 1;
    }
    return 1;
}

static void unperturb(tb_sim *s, const tb_state_field *f, const undo_t *u, int how)
{
    if (how == 2) {
        int32_t *v = tb_sf_data_mut(s, f);
        int32_t t = v[0];
        v[0] = v[s->n - 1];
        v[s->n - 1] = t;
    } else if (how == 1) {
        restore(u);
    }
}

/* ------------------------------------------------------------- the tests */

/* The table itself: unique tags and paths, exactly one count and one
 * scene row, every dataset in a group of the layout. */
static void test_table(void)
{
    int counts = 0, scenes = 0;
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        counts += f->kind == TB_SF_COUNT;
        scenes += f->kind == TB_SF_SCENE;
        for (size_t j = 0; j < k; j++) {
            CHECK(strcmp(f->tag, tb_state_fields[j].tag) != 0, "tag %s twice", f->tag);
            CHECK(strcmp(f->path, tb_state_fields[j].path) != 0, "path %s twice", f->path);
        }
        if (f->kind == TB_SF_PARTICLES || f->kind == TB_SF_PAIRS) {
            int in = 0;
            for (size_t g = 0; g < tb_state_ngroups; g++) {
                size_t l = strlen(tb_state_groups[g]);
                in |= !strncmp(f->path, tb_state_groups[g], l) && f->path[l] == '/' &&
                      !strchr(f->path + l + 1, '/');
            }
            CHECK(in, "dataset %s is in none of the layout's groups", f->path);
        } else {
            CHECK(f->path[0] != '/', "attribute %s is not a root attribute name", f->path);
        }
    }
    CHECK(counts == 1 && scenes == 1, "%d count rows, %d scene rows", counts, scenes);
}

/* Every row round-trips bit for bit, as written and after a perturbation
 * of its own: the value read is the perturbed one, so the reader took it
 * from the file into the row's place, and the writer wrote it from there
 * (a row's default, what tb_sim_create leaves, cannot equal both). */
static void test_round_trips(const tb_scene *sc, tb_sim *s, const char *label)
{
    tb_sim r, r0;
    tb_error err;
    char name[64];
    snprintf(name, sizeof name, "%s-base", label);
    int rc = round_trip(s, sc, name, &r0, &err);
    CHECK(rc == TB_OK, "%s: the checkpoint does not read back: %s", label, rc ? err.msg : "");
    if (rc) return;
    const char *diff0 = tb_state_diff(s, &r0);
    CHECK(diff0 == NULL, "%s: row %s does not round-trip", label, diff0);
    int trips = 0, refusals = 0;
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        undo_t u;
        int how = perturb(s, f, &u);
        if (!how) continue;
        /* the comparison sees the change (it is not blind to this row) */
        CHECK(!tb_state_field_equal(s, &r0, f) && tb_state_diff(s, &r0) == f->tag,
              "%s: row %s perturbed compares equal to the unperturbed state", label, f->tag);
        snprintf(name, sizeof name, "%s-%s", label, f->tag);
        rc = round_trip(s, sc, name, &r, &err);
        if (rc == TB_OK) {
            trips++;
            CHECK(tb_state_field_equal(s, &r, f), "%s: row %s perturbed does not round-trip", label, f->tag);
            const char *diff = tb_state_diff(s, &r);
            CHECK(diff == NULL, "%s: row %s perturbed: row %s read back differs", label, f->tag, diff);
            tb_sim_free(&r);
        } else {
            /* a value the reader checks against the scene: the writer
             * refuses it at its read-back, naming the row */
            char named[96];
            snprintf(named, sizeof named, "refused: %s = ", f->path);
            refusals++;
            CHECK(strstr(err.msg, named) != NULL, "%s: row %s perturbed is refused without "
                  "naming %s: %s", label, f->tag, f->path, err.msg);
        }
        unperturb(s, f, &u, how);
    }
    tb_sim_free(&r0);
    printf("%s: %d rows perturbed round-trip, %d refused by name\n", label, trips, refusals);
    CHECK(trips > 0, "%s: no row round-tripped", label);
}

/* Perturbing any one row changes the hash, restoring it gives the hash
 * back; derived data leaves it alone. */
static void test_hash(tb_sim *s, const char *label)
{
    char base[33], h[33];
    tb_state_hash(s, base);
    int tested = 0;
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        undo_t u;
        int how = 0;
        if (f->kind == TB_SF_DERIVED) continue;   /* a function of the rows hashed */
        if (f->kind == TB_SF_COUNT) {
            s->n--;   /* fewer rows: every table shorter, nothing read beyond */
        } else if (f->kind == TB_SF_SCENE) {
            s->scene.gravity = nextafter(s->scene.gravity, INFINITY);
        } else {
            how = perturb(s, f, &u);
            if (!how) {
                CHECK(!tb_sf_present(s, f), "%s: row %s present but not perturbed", label, f->tag);
                continue;
            }
        }
        tb_state_hash(s, h);
        CHECK(strcmp(h, base) != 0, "%s: perturbing row %s leaves the hash %s", label, f->tag, h);
        if (f->kind == TB_SF_COUNT) s->n++;
        else if (f->kind == TB_SF_SCENE) s->scene.gravity = nextafter(s->scene.gravity, 0.0);
        else unperturb(s, f, &u, how);
        tb_state_hash(s, h);
        CHECK(strcmp(h, base) == 0, "%s: row %s restored: hash %s, was %s", label, f->tag, h, base);
        tested++;
    }
    printf("%s: %d rows change the hash\n", label, tested);

    /* not state: derived, diagnostics, a history entry with u = 0 */
    s->dcontact[0] *= 0.5;
    s->mass[1] *= 2.0;
    s->work_wall += 1.0;
    s->dissipated += 1.0;
    int64_t zero = -1;
    for (int64_t k = 0; s->pairs.u && k < s->pairs.n && zero < 0; k++)
        if (!tb_state_pair_kept(&s->pairs.u[k])) zero = k;
    int32_t j0 = zero >= 0 ? s->pairs.j[zero] : 0;
    if (zero >= 0) s->pairs.j[zero] = s->pairs.i[zero] + 4;   /* a pair not kept moved */
    tb_state_hash(s, h);
    CHECK(strcmp(h, base) == 0, "%s: derived data changed the hash", label);
    if (zero >= 0) s->pairs.j[zero] = j0;
    s->dcontact[0] = s->diameter[0];
    tb_sim_set_masses(s);
    s->work_wall -= 1.0;
    s->dissipated -= 1.0;
}

/* The object names under the root, collected by H5Ovisit. */
typedef struct { char names[64][80]; int n; } nameset;

static herr_t visit_dataset(hid_t obj, const char *name, const H5O_info_t *info, void *data)
{
    (void)obj;
    nameset *ns = data;
    if (info->type == H5O_TYPE_DATASET && ns->n < 64)
        snprintf(ns->names[ns->n++], sizeof ns->names[0], "/%s", name);
    return 0;
}

static herr_t visit_attr(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)loc;
    (void)info;
    nameset *ns = data;
    if (ns->n < 64) snprintf(ns->names[ns->n++], sizeof ns->names[0], "%s", name);
    return 0;
}

static int has(const nameset *ns, const char *name)
{
    for (int k = 0; k < ns->n; k++)
        if (!strcmp(ns->names[k], name)) return 1;
    return 0;
}

/* The root attributes that describe the state or check it, outside the
 * table (docs/checkpoint.md, root attributes). */
static const char *const descriptive[] = {"format_version", "state_hash", "build",
                                          "species_names"};

static int in_table(const char *name, int datasets, const tb_sim *s)
{
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        int ds = f->kind == TB_SF_PARTICLES || f->kind == TB_SF_PAIRS;
        if (ds != datasets || !tb_sf_present(s, f)) continue;
        if (!strcmp(f->path, name) || (f->path2 && !strcmp(f->path2, name))) return 1;
    }
    return 0;
}

static void test_names(const tb_sim *s, const char *label)
{
    char path[1024], name[64];
    snprintf(name, sizeof name, "%s-names", label);
    tb_error err;
    int rc = write_ckpt(s, name, path, sizeof path, &err);
    CHECK(rc == TB_OK, "%s: write: %s", label, rc ? err.msg : "");
    if (rc) return;
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(fid >= 0, "%s does not open", path);
    if (fid < 0) return;
    nameset ds = {.n = 0}, at = {.n = 0};
    H5Ovisit2(fid, H5_INDEX_NAME, H5_ITER_NATIVE, visit_dataset, &ds, H5O_INFO_BASIC);
    H5Aiterate2(fid, H5_INDEX_NAME, H5_ITER_NATIVE, NULL, visit_attr, &at);
    /* the derived values, as the row computes them */
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind != TB_SF_DERIVED) continue;
        double v = -1.0, want = f->derive(s);
        hid_t a = H5Aopen(fid, f->path, H5P_DEFAULT);
        CHECK(a >= 0 && H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0 && !memcmp(&v, &want, sizeof v),
              "%s: attribute %s holds %.17g, its row gives %.17g", label, f->path, v, want);
        if (a >= 0) H5Aclose(a);
    }
    H5Fclose(fid);

    /* every dataset is a row's (or ckpt_output.c's), every present row's
     * dataset is there; the absent ones are not */
    int nd = 0;
    for (int k = 0; k < ds.n; k++) {
        if (!strncmp(ds.names[k], "/output/", 8) || !strncmp(ds.names[k], "/diagnostics/", 13)) continue;
        nd++;
        CHECK(in_table(ds.names[k], 1, s), "%s: dataset %s is not in the state table", label,
              ds.names[k]);
    }
    int want = 0;
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind != TB_SF_PARTICLES && f->kind != TB_SF_PAIRS) continue;
        int present = tb_sf_present(s, f);
        CHECK(has(&ds, f->path) == present, "%s: dataset %s %s", label, f->path,
              present ? "missing" : "written for a state without it");
        if (f->path2)
            CHECK(has(&ds, f->path2) == present, "%s: dataset %s %s", label, f->path2,
                  present ? "missing" : "written for a state without it");
        want += present * (f->path2 ? 2 : 1);
    }
    CHECK(nd == want, "%s: %d state datasets in the file, %d in the table", label, nd, want);

    /* the root attributes: the table's and the descriptive ones, no other */
    int na = 0;
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind == TB_SF_PARTICLES || f->kind == TB_SF_PAIRS) continue;
        CHECK(has(&at, f->path), "%s: root attribute %s missing", label, f->path);
        na++;
    }
    for (size_t k = 0; k < sizeof descriptive / sizeof *descriptive; k++) {
        CHECK(has(&at, descriptive[k]), "%s: root attribute %s missing", label, descriptive[k]);
        na++;
    }
    for (int k = 0; k < at.n; k++) {
        int known = in_table(at.names[k], 0, s);
        for (size_t j = 0; j < sizeof descriptive / sizeof *descriptive; j++)
            known |= !strcmp(at.names[k], descriptive[j]);
        CHECK(known, "%s: root attribute %s is neither in the table nor descriptive", label,
              at.names[k]);
    }
    CHECK(at.n == na, "%s: %d root attributes, expected %d", label, at.n, na);
    printf("%s: %d state datasets and %d root attributes, as the table says\n", label, nd, at.n);
}

int main(void)
{
    snprintf(tmproot, sizeof tmproot, "/tmp/tb_test_state_fields_XXXXXX");
    if (!mkdtemp(tmproot)) {
        perror("mkdtemp");
        return 2;
    }
    H5set_free_list_limits(0, 0, 0, 0, 0, 0);
    CHECK(tb_h5zstd_register() == 0, "zstd filter registers");
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);

    test_table();

    /* every optional table present, then none */
    tb_scene rough = make_scene(1), smooth = make_scene(0);
    tb_sim a, b;
    make_sim(&a, &rough, 60, 1);
    make_sim(&b, &smooth, 40, 2);
    CHECK(a.has_history && a.wall_u && a.plate_u[0] && a.plate_u[1], "the rough scene keeps every history");
    CHECK(!b.has_history && !b.wall_u && !b.plate_u[0] && !b.plate_u[1], "the smooth scene keeps none");

    /* the hashes these states had before the table (the code of
     * checkpoint.c/state_hash.c at d4dbeba, which listed the fields) */
    char h[33];
    tb_state_hash(&a, h);
    CHECK(!strcmp(h, "19ec8bd0211fd7405b41c7f307da2d64"), "rough fixture: state hash %s", h);
    tb_state_hash(&b, h);
    CHECK(!strcmp(h, "2048d0c00528834df4d196296c04814a"), "smooth fixture: state hash %s", h);

    test_round_trips(&rough, &a, "rough");
    test_round_trips(&smooth, &b, "smooth");
    test_hash(&a, "rough");
    test_hash(&b, "smooth");
    test_names(&a, "rough");
    test_names(&b, "smooth");

    tb_sim_free(&a);
    tb_sim_free(&b);
    if (!check_failures) rm_tree(tmproot);
    else fprintf(stderr, "files left in %s\n", tmproot);
    return check_report("test_state_fields");
}
