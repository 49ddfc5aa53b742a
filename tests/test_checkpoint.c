/* Checkpoints (docs/checkpoint.md): a round trip is bit-exact, the files use
 * the documented filters and are byte-reproducible, retention keeps the
 * newest three, and every kind of bad checkpoint (flipped bytes, truncation,
 * wrong format, changed physics, inconsistent sizes, bad ids, species, NaNs)
 * is refused by name, with a fall back to the older good one. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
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
#include "state_hash.h"

/* HDF5 1.10.8 leaks the partly decoded object header when a corrupted one
 * fails its checksum (the error path of H5C_protect); the fault-injection
 * tests below provoke exactly that, on purpose. libhdf5 has no frame
 * pointers, so with the default (fast) unwinder such a leak's stack ends in
 * libhdf5 and only the module name matches. That also excuses the zstd
 * filter's buffers, the one code of ours HDF5 calls back; with
 * ASAN_OPTIONS=fast_unwind_on_malloc=0 (minutes) the stacks are whole and
 * H5C_protect alone is excused. */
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

static tb_scene make_scene(void)
{
    tb_scene sc;
    memset(&sc, 0, sizeof sc);
    strcpy(sc.path, "test_checkpoint.scene");
    sc.length = 24.0;
    sc.diameter = 16.0;
    sc.omega = 0.2;
    sc.gravity = 5.0;
    sc.wall_rough = 1;
    sc.end_plates_rough = 1;
    sc.kn = 1000.0;
    sc.gamma_n = 5.0;
    sc.kg = 500.0;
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
    sc.dt_auto = 0;
    sc.dt = 0.005;
    sc.revolutions = 6;
    return sc;
}

static tb_vec3 rvec(uint64_t *x, double scale)
{
    tb_vec3 v = {scale * (2 * uni(x) - 1), scale * (2 * uni(x) - 1), scale * (2 * uni(x) - 1)};
    return v;
}

/* n particles with pseudo-random contents and a history table of npairs
 * pairs sorted by (i, j), every fifth u zero (to be dropped), one -0.0
 * (to be kept). */
static void make_sim(tb_sim *s, const tb_scene *sc, int64_t n, int64_t npairs, uint64_t seed)
{
    tb_error err;
    if (tb_sim_create(s, sc, n, &err)) {
        fprintf(stderr, "tb_sim_create: %s\n", err.msg);
        exit(2);
    }
    uint64_t x = seed;
    for (int64_t p = 0; p < n; p++) {
        s->id[p] = (int32_t)p;
        s->species[p] = (int32_t)(mix(&x) % (uint64_t)sc->nspecies);
        s->diameter[p] = sc->species[s->species[p]].diameter - 0.2 * uni(&x);
        s->dcontact[p] = s->diameter[p];
        s->pos[p] = rvec(&x, 7.0);
        s->vel[p] = rvec(&x, 0.5);
        s->omega[p] = rvec(&x, 1.0);
        s->force[p] = rvec(&x, 100.0);
        s->torque[p] = rvec(&x, 10.0);
        if (s->wall_u) s->wall_u[p] = (p % 3) ? (tb_vec3){0, 0, 0} : rvec(&x, 0.05);
        if (s->plate_u[0]) s->plate_u[0][p] = (p % 7) ? (tb_vec3){0, 0, 0} : rvec(&x, 0.05);
        if (s->plate_u[1]) s->plate_u[1][p] = (p % 11) ? (tb_vec3){0, 0, 0} : rvec(&x, 0.05);
    }
    tb_sim_set_masses(s);
    s->step = 1234;
    s->grow_scale0 = 0.7;
    s->grow_steps = 400;
    for (int k = 0; k < 4; k++) s->rng[k] = mix(&x);

    if (s->has_history && npairs > 0) {
        if (tb_pairlist_reserve(&s->pairs, npairs, 1)) exit(2);
        int64_t k = 0;
        for (int64_t i = 0; i < n && k < npairs; i++)
            for (int64_t j = i + 1; j < n && j <= i + 3 && k < npairs; j++) {
                s->pairs.i[k] = (int32_t)i;
                s->pairs.j[k] = (int32_t)j;
                s->pairs.u[k] = (k % 5 == 0) ? (tb_vec3){0, 0, 0} : rvec(&x, 0.05);
                k++;
            }
        if (k > 1) s->pairs.u[1] = (tb_vec3){-0.0, 0.0, 0.0};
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

static void rundir(char *out, size_t len, const char *name)
{
    snprintf(out, len, "%s/%s", tmproot, name);
    mkdir(out, 0777);
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static unsigned char *slurp(const char *path, long *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    *len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)*len + 1);
    if (b && fread(b, 1, (size_t)*len, f) != (size_t)*len) { free(b); b = NULL; }
    fclose(f);
    if (b) b[*len] = 0;
    return b;
}

static int spit(const char *path, const unsigned char *b, long len)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    size_t w = fwrite(b, 1, (size_t)len, f);
    fclose(f);
    return w == (size_t)len ? 0 : -1;
}

static void flip_byte(const char *path, long off)
{
    int fd = open(path, O_RDWR);
    unsigned char c;
    if (fd < 0 || pread(fd, &c, 1, off) != 1) { perror(path); exit(2); }
    c ^= 0x5a;
    if (pwrite(fd, &c, 1, off) != 1) { perror(path); exit(2); }
    close(fd);
}

/* stderr into a file while `capture_begin` .. `capture_end` */
static int saved_stderr = -1;
static char capture_path[512];

static void capture_begin(void)
{
    fflush(stderr);
    snprintf(capture_path, sizeof capture_path, "%s/stderr.txt", tmproot);
    int fd = open(capture_path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    saved_stderr = dup(2);
    dup2(fd, 2);
    close(fd);
}

static char *capture_end(void)
{
    fflush(stderr);
    dup2(saved_stderr, 2);
    close(saved_stderr);
    long len;
    char *b = (char *)slurp(capture_path, &len);
    return b ? b : calloc(1, 1);
}

static int vec_eq(const tb_vec3 *a, const tb_vec3 *b, int64_t n)
{
    if (!a || !b) return a == b;
    return memcmp(a, b, (size_t)n * sizeof *a) == 0;
}

/* The first part of the state that the checkpoint carries in which b
 * differs from a (bit for bit), or NULL when b is a's state exactly. */
static const char *state_diff(const tb_sim *a, const tb_sim *b)
{
    int64_t n = a->n;
    if (b->n != n) return "n";
    if (memcmp(a->id, b->id, (size_t)n * sizeof *a->id)) return "id";
    if (memcmp(a->species, b->species, (size_t)n * sizeof *a->species)) return "species";
    if (memcmp(a->diameter, b->diameter, (size_t)n * sizeof(double))) return "diameter";
    if (memcmp(b->dcontact, b->diameter, (size_t)n * sizeof(double))) return "dcontact";
    if (memcmp(a->mass, b->mass, (size_t)n * sizeof(double))) return "mass";
    if (memcmp(a->inv_inertia, b->inv_inertia, (size_t)n * sizeof(double))) return "inertia";
    if (!vec_eq(a->pos, b->pos, n)) return "pos";
    if (!vec_eq(a->vel, b->vel, n)) return "vel";
    if (!vec_eq(a->omega, b->omega, n)) return "omega";
    if (!vec_eq(a->force, b->force, n)) return "force";
    if (!vec_eq(a->torque, b->torque, n)) return "torque";
    if (!vec_eq(a->wall_u, b->wall_u, n)) return "wall_u";
    if (!vec_eq(a->plate_u[0], b->plate_u[0], n)) return "plate0_u";
    if (!vec_eq(a->plate_u[1], b->plate_u[1], n)) return "plate1_u";
    if (a->step != b->step) return "step";
    if (memcmp(&a->dt, &b->dt, sizeof a->dt)) return "dt";
    if (memcmp(&a->grow_scale0, &b->grow_scale0, sizeof(double))) return "grow_scale0";
    if (a->grow_steps != b->grow_steps) return "grow_steps";
    if (memcmp(a->rng, b->rng, sizeof a->rng)) return "rng";
    if (memcmp(&a->dmax, &b->dmax, sizeof a->dmax)) return "dmax";

    /* the history table: exactly a's entries with non-zero u, in order */
    const tb_pairlist *pa = &a->pairs, *pb = &b->pairs;
    int64_t k2 = 0;
    static const tb_vec3 zero = {0, 0, 0};
    for (int64_t k = 0; pa->u && k < pa->n; k++) {
        if (!memcmp(&pa->u[k], &zero, sizeof zero)) continue;
        if (k2 >= pb->n || pb->i[k2] != pa->i[k] || pb->j[k2] != pa->j[k] ||
            memcmp(&pb->u[k2], &pa->u[k], sizeof zero))
            return "history table";
        k2++;
    }
    if (k2 != pb->n) return "history table length";

    char ha[33], hb[33];
    tb_state_hash(a, ha);
    tb_state_hash(b, hb);
    if (strcmp(ha, hb)) return "state hash";
    return NULL;
}

/* Compares every part of the state that the checkpoint carries. */
static void check_same_state(const tb_sim *a, const tb_sim *b, const char *what)
{
    const char *diff = state_diff(a, b);
    CHECK(diff == NULL, "%s: the state read differs from the one written in %s", what, diff);
}

/* Reads the newest checkpoint of dir, expecting success at step `step`
 * (or failure when step < 0); returns the captured stderr (caller frees)
 * and leaves the error in err. */
static char *read_expect(const char *dir, const tb_scene *sc, int64_t step, tb_error *err,
                         tb_sim *out)
{
    tb_sim r;
    char used[4096] = "";
    if (out) memset(out, 0, sizeof *out);   /* a refused read leaves nothing to free */
    capture_begin();
    int rc = tb_checkpoint_read_latest(&r, dir, sc, used, sizeof used, err);
    char *log = capture_end();
    if (step >= 0) {
        CHECK(rc == TB_OK, "read %s: %s", dir, err->msg);
        if (rc == TB_OK) {
            CHECK(r.step == step, "read %s: step %lld, expected %lld", dir, (long long)r.step,
                  (long long)step);
            char want[64];
            snprintf(want, sizeof want, "ckpt-%012lld.h5", (long long)step);
            CHECK(strstr(used, want) != NULL, "path_out %s does not name %s", used, want);
            if (out) *out = r;
            else tb_sim_free(&r);
        }
    } else {
        CHECK(rc == TB_EINVAL, "read %s should be refused, rc %d", dir, rc);
        if (rc == TB_OK) tb_sim_free(&r);
    }
    return log;
}

static void write_ok(const tb_sim *s, const char *dir, char *path, size_t len)
{
    tb_error err;
    int rc = tb_checkpoint_write(s, dir, path, len, &err);
    CHECK(rc == TB_OK, "write %s: %s", dir, rc ? err.msg : "");
}

/* ------------------------------------------------------------- the tests */

static void test_round_trip(const tb_scene *sc, const tb_sim *s, char *path, size_t len)
{
    char dir[512];
    rundir(dir, sizeof dir, "roundtrip");
    write_ok(s, dir, path, len);
    char want[600];
    snprintf(want, sizeof want, "%s/checkpoints/ckpt-000000001234.h5", dir);
    CHECK(!strcmp(path, want), "path %s, expected %s", path, want);

    tb_error err;
    tb_sim r;
    char *log = read_expect(dir, sc, s->step, &err, &r);
    CHECK(log[0] == '\0', "unexpected warnings: %s", log);
    free(log);
    check_same_state(s, &r, "round trip");
    CHECK(r.pairs.n > 100 && r.pairs.n < s->pairs.n, "history kept %lld of %lld", (long long)r.pairs.n,
          (long long)s->pairs.n);
    tb_sim_free(&r);

    long sz = file_size(path);
    printf("checkpoint of %lld particles, %lld pairs: %ld bytes, %.1f bytes/particle\n",
           (long long)s->n, (long long)s->pairs.n, sz, (double)sz / (double)s->n);
}

static void check_dcpl(hid_t fid, const char *name)
{
    hid_t d = H5Dopen2(fid, name, H5P_DEFAULT);
    CHECK(d >= 0, "open %s", name);
    if (d < 0) return;
    hid_t p = H5Dget_create_plist(d);
    int nf = H5Pget_nfilters(p);
    CHECK(nf == 3, "%s: %d filters", name, nf);
    H5Z_filter_t want[3] = {H5Z_FILTER_FLETCHER32, H5Z_FILTER_SHUFFLE, TB_H5Z_FILTER_ZSTD};
    for (int k = 0; k < nf && k < 3; k++) {
        unsigned flags, cd[8];
        size_t ncd = 8;
        char fname[64];
        H5Z_filter_t f = H5Pget_filter2(p, (unsigned)k, &flags, &ncd, cd, sizeof fname, fname, NULL);
        CHECK(f == want[k], "%s: filter %d is %d, expected %d", name, k, (int)f, (int)want[k]);
        if (f == TB_H5Z_FILTER_ZSTD) {
            CHECK(ncd >= 1 && cd[0] == 3, "%s: zstd level %u", name, ncd ? cd[0] : 0);
            CHECK(!strcmp(fname, "zstd"), "%s: filter name %s", name, fname);
        }
    }
    CHECK(H5Pget_layout(p) == H5D_CHUNKED, "%s: not chunked", name);
    H5Pclose(p);
    H5Dclose(d);
}

static void test_filters(const char *path)
{
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(fid >= 0, "open %s", path);
    if (fid < 0) return;
    const char *names[] = {"/particles/position", "/particles/velocity", "/particles/angular_velocity",
                           "/particles/force", "/particles/torque", "/particles/diameter",
                           "/particles/species", "/particles/id", "/contacts/pair_id", "/contacts/u",
                           "/walls/wall_u", "/walls/plate0_u", "/walls/plate1_u"};
    for (size_t k = 0; k < sizeof names / sizeof *names; k++) check_dcpl(fid, names[k]);

    /* and every chunk really went through zstd (filter mask bit 2 clear) */
    hid_t d = H5Dopen2(fid, "/particles/position", H5P_DEFAULT);
    hid_t fs = H5Dget_space(d);
    hsize_t nchunks = 0;
    H5Dget_num_chunks(d, fs, &nchunks);
    CHECK(nchunks == 1, "position has %llu chunks", (unsigned long long)nchunks);
    unsigned mask = 99;
    haddr_t addr;
    hsize_t size = 0, off[2];
    H5Dget_chunk_info(d, fs, 0, off, &mask, &addr, &size);
    CHECK(mask == 0, "position chunk filter mask %u", mask);
    CHECK(size > 0 && size < 24000 + 4, "position chunk of %llu bytes", (unsigned long long)size);
    H5Sclose(fs);
    H5Dclose(d);
    H5Fclose(fid);
}

static void test_reproducible(const tb_sim *s, const char *first)
{
    char dir[512], path[4096];
    rundir(dir, sizeof dir, "again");
    sleep(1);  /* object timestamps, were they on, would differ now */
    write_ok(s, dir, path, sizeof path);
    long la, lb;
    unsigned char *a = slurp(first, &la), *b = slurp(path, &lb);
    CHECK(a && b && la == lb && !memcmp(a, b, (size_t)la), "the same state gave different bytes (%ld, %ld)",
          la, lb);
    free(a);
    free(b);
}

/* Address and stored size of the first chunk of a dataset. */
static int chunk_at(const char *path, const char *name, haddr_t *addr, hsize_t *size)
{
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t d = H5Dopen2(fid, name, H5P_DEFAULT);
    hid_t fs = H5Dget_space(d);
    unsigned mask;
    hsize_t off[2];
    herr_t rc = H5Dget_chunk_info(d, fs, 0, off, &mask, addr, size);
    H5Sclose(fs);
    H5Dclose(d);
    H5Fclose(fid);
    return rc;
}

static void test_fallback(const tb_scene *sc, tb_sim *s)
{
    char dir[512], p100[4096], p200[4096];
    rundir(dir, sizeof dir, "fallback");
    int64_t step0 = s->step;
    s->step = 100;
    write_ok(s, dir, p100, sizeof p100);
    s->step = 200;
    s->pos[0].x += 1.0;
    write_ok(s, dir, p200, sizeof p200);
    long len;
    unsigned char *good200 = slurp(p200, &len);

    tb_error err;
    char *log = read_expect(dir, sc, 200, &err, NULL);
    free(log);

    /* a flipped byte inside the position chunk: Fletcher32 or zstd refuse it */
    haddr_t addr;
    hsize_t csize;
    CHECK(chunk_at(p200, "/particles/position", &addr, &csize) >= 0, "chunk info");
    flip_byte(p200, (long)(addr + csize / 2));
    log = read_expect(dir, sc, 100, &err, NULL);
    CHECK(strstr(log, "ckpt-000000000200.h5") && strstr(log, "position"),
          "the warning names the bad file and dataset: %s", log);
    free(log);

    /* bytes flipped in the second half of the file (mostly data) */
    const double where[] = {0.55, 0.7, 0.85, 0.97};
    for (size_t k = 0; k < sizeof where / sizeof *where; k++) {
        spit(p200, good200, len);
        flip_byte(p200, (long)(where[k] * (double)len));
        log = read_expect(dir, sc, 100, &err, NULL);
        CHECK(strstr(log, "ckpt-000000000200.h5") != NULL, "flip at %.2f: warning %s", where[k], log);
        free(log);
    }

    /* a truncated file */
    spit(p200, good200, len);
    CHECK(truncate(p200, len / 2) == 0, "truncate");
    log = read_expect(dir, sc, 100, &err, NULL);
    CHECK(strstr(log, "ckpt-000000000200.h5") && strstr(log, "refused"), "truncation warning: %s", log);
    free(log);

    /* an empty file, and garbage */
    CHECK(truncate(p200, 0) == 0, "truncate");
    log = read_expect(dir, sc, 100, &err, NULL);
    CHECK(strstr(log, "does not open as HDF5") != NULL, "empty file warning: %s", log);
    free(log);

    /* both bad: refused, naming both */
    CHECK(truncate(p100, 1000) == 0, "truncate");
    log = read_expect(dir, sc, -1, &err, NULL);
    CHECK(strstr(err.msg, "ckpt-000000000100.h5") && strstr(err.msg, "ckpt-000000000200.h5"),
          "the error names both: %s", err.msg);
    free(log);

    free(good200);
    s->pos[0].x -= 1.0;
    s->step = step0;
}

/* Rewrites a root attribute of a checkpoint in place. */
static void set_attr(const char *path, const char *name, hid_t type, const void *v)
{
    hid_t fid = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    H5Adelete(fid, name);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(fid, name, type, sp, H5P_DEFAULT, H5P_DEFAULT);
    CHECK(a >= 0 && H5Awrite(a, type, v) >= 0, "rewrite %s in %s", name, path);
    H5Aclose(a);
    H5Sclose(sp);
    H5Fclose(fid);
}

/* Overwrites element `row` (all columns) of a dataset in place. */
static void set_row(const char *path, const char *name, hid_t mtype, int cols, hsize_t row, const void *v)
{
    hid_t fid = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t d = H5Dopen2(fid, name, H5P_DEFAULT);
    hid_t fs = H5Dget_space(d);
    hsize_t start[2] = {row, 0}, count[2] = {1, (hsize_t)cols};
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
    hid_t ms = H5Screate_simple(cols ? 2 : 1, count, NULL);
    CHECK(H5Dwrite(d, mtype, ms, fs, H5P_DEFAULT, v) >= 0, "rewrite %s", name);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
    H5Fclose(fid);
}

/* A single checkpoint, modified by `edit`, must be refused with `expect`
 * in the message. */
static void expect_refused(const tb_scene *sc, const tb_sim *s, const char *tag,
                           void (*edit)(const char *path), const char *expect)
{
    char dir[512], path[4096];
    rundir(dir, sizeof dir, tag);
    write_ok(s, dir, path, sizeof path);
    edit(path);
    tb_error err;
    char *log = read_expect(dir, sc, -1, &err, NULL);
    CHECK(strstr(err.msg, expect) && strstr(err.msg, "ckpt-000000001234.h5"),
          "%s: message should name the file and say \"%s\": %s", tag, expect, err.msg);
    free(log);
}

static void edit_version(const char *path)
{
    int v = 99;
    set_attr(path, "format_version", H5T_NATIVE_INT, &v);
}

static void edit_n_particles(const char *path)
{
    int64_t n = 1001;
    set_attr(path, "n_particles", H5T_NATIVE_INT64, &n);
}

static void edit_n_huge(const char *path)
{
    int64_t n = (int64_t)1 << 40;
    set_attr(path, "n_particles", H5T_NATIVE_INT64, &n);
}

static void edit_dup_id(const char *path)
{
    int32_t id = 5;
    set_row(path, "/particles/id", H5T_NATIVE_INT32, 0, 6, &id);
}

static void edit_species(const char *path)
{
    int32_t c = 2;
    set_row(path, "/particles/species", H5T_NATIVE_INT32, 0, 17, &c);
}

static void edit_nan(const char *path)
{
    double v[3] = {0.0, NAN, 0.0};
    set_row(path, "/particles/velocity", H5T_NATIVE_DOUBLE, 3, 42, v);
}

static void edit_value(const char *path)
{
    double v[3] = {1.0, 2.0, 3.0};
    set_row(path, "/particles/torque", H5T_NATIVE_DOUBLE, 3, 3, v);
}

static void edit_pair(const char *path)
{
    int32_t ids[2] = {9, 3};  /* i > j */
    set_row(path, "/contacts/pair_id", H5T_NATIVE_INT32, 2, 2, ids);
}

static void edit_pair_range(const char *path)
{
    int32_t ids[2] = {3, 5000};
    set_row(path, "/contacts/pair_id", H5T_NATIVE_INT32, 2, 2, ids);
}

static void edit_step(const char *path)
{
    int64_t st = 1235;
    set_attr(path, "step", H5T_NATIVE_INT64, &st);
}

static void edit_drop_walls(const char *path)
{
    hid_t fid = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    CHECK(H5Ldelete(fid, "/walls/plate1_u", H5P_DEFAULT) >= 0, "delete plate1_u");
    H5Fclose(fid);
}

static void test_refusals(const tb_scene *sc, const tb_sim *s)
{
    expect_refused(sc, s, "version", edit_version, "format version 99");
    expect_refused(sc, s, "nparticles", edit_n_particles, "n_particles is 1001");
    expect_refused(sc, s, "nhuge", edit_n_huge, "n_particles = 1099511627776 is out of range");
    expect_refused(sc, s, "dupid", edit_dup_id, "id 5 appears twice");
    expect_refused(sc, s, "species", edit_species, "species 2");
    expect_refused(sc, s, "nan", edit_nan, "non-finite velocity");
    expect_refused(sc, s, "value", edit_value, "state hash");
    expect_refused(sc, s, "pair", edit_pair, "not a pair i < j");
    expect_refused(sc, s, "pairrange", edit_pair_range, "5000");
    expect_refused(sc, s, "step", edit_step, "state hash");
    expect_refused(sc, s, "nowalls", edit_drop_walls, "no dataset /walls/plate1_u");

    /* a changed scene: refused, saying the physics changed */
    char dir[512], path[4096];
    rundir(dir, sizeof dir, "scene");
    write_ok(s, dir, path, sizeof path);
    tb_scene sc2 = *sc;
    sc2.kn = 1001.0;
    tb_error err;
    char *log = read_expect(dir, &sc2, -1, &err, NULL);
    CHECK(strstr(err.msg, "the scene's physics changed since this run started") &&
          strstr(err.msg, "ckpt-000000001234.h5"), "changed scene: %s", err.msg);
    free(log);
    /* dt is physics too */
    sc2 = *sc;
    sc2.dt = 0.004;
    log = read_expect(dir, &sc2, -1, &err, NULL);
    CHECK(strstr(err.msg, "physics") != NULL, "changed dt: %s", err.msg);
    free(log);

    /* a different build only warns */
    rundir(dir, sizeof dir, "build");
    write_ok(s, dir, path, sizeof path);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, 16);
    set_attr(path, "build", t, "tumbler 0.0.0 x");
    H5Tclose(t);
    log = read_expect(dir, sc, s->step, &err, NULL);
    CHECK(strstr(log, "continuing a run written by a different build") &&
          strstr(log, "tumbler 0.0.0 x") && strstr(log, "may not be bit-identical"),
          "build warning: %s", log);
    free(log);

    /* no checkpoints at all */
    rundir(dir, sizeof dir, "none");
    log = read_expect(dir, sc, -1, &err, NULL);
    CHECK(strstr(err.msg, "no checkpoints") != NULL, "no folder: %s", err.msg);
    free(log);
}

/* A file made by hand: the attributes say 10 particles, the tables disagree. */
static void test_handmade(const tb_scene *sc)
{
    char dir[512], cdir[600], path[700];
    rundir(dir, sizeof dir, "handmade");
    snprintf(cdir, sizeof cdir, "%s/checkpoints", dir);
    mkdir(cdir, 0777);
    snprintf(path, sizeof path, "%s/ckpt-000000000005.h5", cdir);
    hid_t fid = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hid_t sp = H5Screate(H5S_SCALAR);
    int v = TB_CHECKPOINT_FORMAT;
    hid_t a = H5Acreate2(fid, "format_version", H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT, &v);
    H5Aclose(a);
    int64_t n = 10;
    a = H5Acreate2(fid, "n_particles", H5T_STD_I64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &n);
    H5Aclose(a);
    char hash[33];
    tb_scene_physics_hash(sc, hash);
    hid_t st = H5Tcopy(H5T_C_S1);
    H5Tset_size(st, 33);
    a = H5Acreate2(fid, "scene_hash", st, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, st, hash);
    H5Aclose(a);
    H5Tclose(st);
    H5Sclose(sp);
    hid_t g = H5Gcreate2(fid, "/particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char *one[] = {"id", "species"};
    for (int k = 0; k < 2; k++) {
        hsize_t d1 = 10;
        hid_t s1 = H5Screate_simple(1, &d1, NULL);
        hid_t ds = H5Dcreate2(g, one[k], H5T_STD_I32LE, s1, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        H5Dclose(ds);
        H5Sclose(s1);
    }
    hsize_t d1 = 10;
    hid_t s1 = H5Screate_simple(1, &d1, NULL);
    hid_t ds = H5Dcreate2(g, "diameter", H5T_IEEE_F64LE, s1, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(ds);
    H5Sclose(s1);
    hsize_t d2[2] = {9, 3};  /* one row short */
    hid_t s2 = H5Screate_simple(2, d2, NULL);
    ds = H5Dcreate2(g, "position", H5T_IEEE_F64LE, s2, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(ds);
    H5Sclose(s2);
    H5Gclose(g);
    H5Fclose(fid);

    tb_error err;
    char *log = read_expect(dir, sc, -1, &err, NULL);
    CHECK(strstr(err.msg, "/particles/position has 9 rows, but n_particles is 10") != NULL,
          "hand-made file: %s", err.msg);
    free(log);

    /* the same with a 1-D position */
    fid = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(fid, "/particles/position", H5P_DEFAULT);
    s1 = H5Screate_simple(1, &d1, NULL);
    ds = H5Dcreate2(fid, "/particles/position", H5T_IEEE_F64LE, s1, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(ds);
    H5Sclose(s1);
    H5Fclose(fid);
    log = read_expect(dir, sc, -1, &err, NULL);
    CHECK(strstr(err.msg, "rank 1, expected 2") != NULL, "1-D position: %s", err.msg);
    free(log);
}

static void test_prune(const tb_sim *s0, const tb_scene *sc)
{
    char dir[512], path[4096], cdir[600], p[800];
    rundir(dir, sizeof dir, "prune");
    snprintf(cdir, sizeof cdir, "%s/checkpoints", dir);
    mkdir(cdir, 0777);
    /* names that are not checkpoints stay; a dead writer's temp file goes */
    const char *keep[] = {"notes.txt", "ckpt-12.h5", "ckpt-0000000000001.h5", "ckpt-00000000000a.h5"};
    for (size_t k = 0; k < 4; k++) {
        snprintf(p, sizeof p, "%s/%s", cdir, keep[k]);
        spit(p, (const unsigned char *)"x", 1);
    }
    snprintf(p, sizeof p, "%s/.ckpt-000000000077.h5.tmp", cdir);
    spit(p, (const unsigned char *)"x", 1);

    tb_sim s = *s0;  /* shallow: only the step changes */
    for (int64_t st = 10; st <= 50; st += 10) {
        s.step = st;
        write_ok(&s, dir, path, sizeof path);
    }
    for (int64_t st = 10; st <= 50; st += 10) {
        snprintf(p, sizeof p, "%s/ckpt-%012lld.h5", cdir, (long long)st);
        int exists = access(p, F_OK) == 0;
        CHECK(exists == (st >= 30), "step %lld: exists %d", (long long)st, exists);
    }
    for (size_t k = 0; k < 4; k++) {
        snprintf(p, sizeof p, "%s/%s", cdir, keep[k]);
        CHECK(access(p, F_OK) == 0, "%s was removed", keep[k]);
    }
    snprintf(p, sizeof p, "%s/.ckpt-000000000077.h5.tmp", cdir);
    CHECK(access(p, F_OK) != 0, "stale temp file kept");

    /* a rewound run's checkpoint below the newest three is kept anyway */
    s.step = 5;
    write_ok(&s, dir, path, sizeof path);
    CHECK(access(path, F_OK) == 0, "the checkpoint just written was pruned");

    tb_error err;
    char *log = read_expect(dir, sc, 50, &err, NULL);
    free(log);
}

/* A write that fails removes its temporary file, leaves the older
 * checkpoints as they were, and names the file. */
static void test_write_failure(const tb_scene *sc, tb_sim *s)
{
    char dir[512], path[4096], tmp[700], blocker[700];
    rundir(dir, sizeof dir, "writefail");
    int64_t step0 = s->step;
    s->step = 10;
    write_ok(s, dir, path, sizeof path);
    long len;
    unsigned char *before = slurp(path, &len);

    /* the temporary name is taken by a folder: H5Fcreate fails */
    s->step = 20;
    snprintf(tmp, sizeof tmp, "%s/checkpoints/.ckpt-000000000020.h5.tmp", dir);
    mkdir(tmp, 0777);
    tb_error err;
    int rc = tb_checkpoint_write(s, dir, NULL, 0, &err);
    CHECK(rc == TB_EIO, "write over a folder: rc %d", rc);
    CHECK(strstr(err.msg, ".ckpt-000000000020.h5.tmp") != NULL, "message names the file: %s", err.msg);
    rmdir(tmp);
    char final[700];
    snprintf(final, sizeof final, "%s/checkpoints/ckpt-000000000020.h5", dir);
    CHECK(access(final, F_OK) != 0, "a failed write left %s", final);
    long len2;
    unsigned char *after = slurp(path, &len2);
    CHECK(after && len2 == len && !memcmp(before, after, (size_t)len), "the older checkpoint changed");
    free(before);
    free(after);
    char *log = read_expect(dir, sc, 10, &err, NULL);
    free(log);

    /* RUNDIR/checkpoints is a file */
    rundir(dir, sizeof dir, "blocked");
    snprintf(blocker, sizeof blocker, "%s/checkpoints", dir);
    spit(blocker, (const unsigned char *)"x", 1);
    rc = tb_checkpoint_write(s, dir, NULL, 0, &err);
    CHECK(rc == TB_EIO && strstr(err.msg, blocker), "checkpoints is a file: rc %d, %s", rc, err.msg);
    s->step = step0;
}

/* No history at all (mu = 0), an empty history table, and no particles. */
static void test_edges(const tb_scene *sc)
{
    char dir[512], path[4096];
    tb_error err;
    tb_sim s, r;

    tb_scene smooth = *sc;
    for (int a = 0; a < 2; a++) {
        smooth.species[a].mu = 0.0;
        for (int b = 0; b < 2; b++) smooth.mu_pair[a][b] = 0.0;
    }
    make_sim(&s, &smooth, 50, 0, 11);
    CHECK(!s.has_history && !s.wall_u, "smooth scene keeps no history");
    rundir(dir, sizeof dir, "smooth");
    write_ok(&s, dir, path, sizeof path);
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(H5Lexists(fid, "/contacts", H5P_DEFAULT) == 0, "/contacts written without history");
    CHECK(H5Lexists(fid, "/walls", H5P_DEFAULT) == 0, "/walls written without wall histories");
    H5Fclose(fid);
    char *log = read_expect(dir, &smooth, s.step, &err, &r);
    free(log);
    if (r.n == s.n) check_same_state(&s, &r, "smooth");
    tb_sim_free(&r);
    tb_sim_free(&s);

    make_sim(&s, sc, 60, 0, 12);
    rundir(dir, sizeof dir, "nopairs");
    write_ok(&s, dir, path, sizeof path);
    log = read_expect(dir, sc, s.step, &err, &r);
    free(log);
    if (r.n == s.n) {
        check_same_state(&s, &r, "no pairs");
        CHECK(r.pairs.n == 0, "pairs %lld", (long long)r.pairs.n);
    }
    tb_sim_free(&r);
    /* pairs whose u are all zero: an empty table too */
    tb_pairlist_reserve(&s.pairs, 3, 1);
    for (int k = 0; k < 3; k++) {
        s.pairs.i[k] = k;
        s.pairs.j[k] = k + 1;
        s.pairs.u[k] = (tb_vec3){0, 0, 0};
    }
    s.pairs.n = 3;
    s.step++;
    write_ok(&s, dir, path, sizeof path);
    log = read_expect(dir, sc, s.step, &err, &r);
    free(log);
    if (r.n == s.n) check_same_state(&s, &r, "all-zero pairs");
    tb_sim_free(&r);
    tb_sim_free(&s);

    make_sim(&s, sc, 0, 0, 13);
    rundir(dir, sizeof dir, "empty");
    write_ok(&s, dir, path, sizeof path);
    log = read_expect(dir, sc, s.step, &err, &r);
    free(log);
    CHECK(r.n == 0, "empty: n %lld", (long long)r.n);
    if (r.n == 0) check_same_state(&s, &r, "empty");
    tb_sim_free(&r);
    tb_sim_free(&s);
}

/* Offsets [from, to) of the runs of set bytes in map, printed. */
static void print_runs(const char *what, const unsigned char *map, const unsigned char *file, long len)
{
    printf("%s:", what);
    for (long a = 0; a < len;) {
        if (!map[a]) { a++; continue; }
        long b = a, zeros = 0;
        for (; b < len && map[b]; b++) zeros += file[b] == 0;
        printf(" %ld..%ld (%ld zero)", a, b - 1, zeros);
        a = b;
    }
    printf("\n");
}

/* Marks in map the stored bytes of every chunk of every dataset of the
 * file, as HDF5 reports them (addresses and sizes of the filtered chunks). */
static herr_t mark_chunks(hid_t obj, const char *name, const H5O_info_t *info, void *map)
{
    if (info->type != H5O_TYPE_DATASET) return 0;
    hid_t d = H5Dopen2(obj, name, H5P_DEFAULT);
    hid_t fs = H5Dget_space(d);
    hsize_t nchunks = 0;
    if (H5Dget_num_chunks(d, fs, &nchunks) >= 0)
        for (hsize_t k = 0; k < nchunks; k++) {
            hsize_t off[3], size = 0;
            unsigned mask;
            haddr_t addr;
            if (H5Dget_chunk_info(d, fs, k, off, &mask, &addr, &size) >= 0)
                memset((unsigned char *)map + addr, 1, size);
        }
    H5Sclose(fs);
    H5Dclose(d);
    return 0;
}

/* Fault injection over a whole small checkpoint (docs/checkpoint.md): the
 * clean file is read back as the state written, with its hash; every single
 * byte, in turn, with one bit flipped, is refused or read back as exactly
 * that state (bit for bit); and the file cut at every length is refused. A
 * reader that refused everything fails the first check, one that missed a
 * change the second. */
static void test_flip_every_byte(const tb_scene *sc)
{
    tb_sim s;
    make_sim(&s, sc, 12, 12, 99);   /* every table present, a few KB */
    CHECK(s.has_history && s.pairs.n == 12, "the small state has a history table");
    char dir[512], path[4096];
    rundir(dir, sizeof dir, "flip");
    write_ok(&s, dir, path, sizeof path);
    char want[33];
    tb_state_hash(&s, want);
    long len = 0;
    unsigned char *good = slurp(path, &len);
    CHECK(good && len > 1000, "checkpoint of %ld bytes", len);
    if (!good) return;

    tb_sim r;
    tb_error err;
    capture_begin();
    int rc = tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err);
    free(capture_end());
    CHECK(rc == TB_OK, "the clean checkpoint is refused: %s", err.msg);
    if (rc == TB_OK) {
        char got[33];
        tb_state_hash(&r, got);
        CHECK(!strcmp(got, want), "the clean checkpoint reads with state hash %s, written %s", got, want);
        check_same_state(&s, &r, "clean checkpoint");
        tb_sim_free(&r);
    }

    /* 20000 reads: with HDF5's free lists on, each file open reuses the
     * metadata cache's blocks instead of allocating (and, under ASan,
     * clearing) half a megabyte anew: 5 times faster under ASan. Leaks are
     * still seen (the lists stay reachable); off again at the end. */
    H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
    int fd = open(path, O_RDWR);
    CHECK(fd >= 0, "open %s: %s", path, strerror(errno));
    unsigned char *kept = calloc((size_t)len, 1);
    long accepted = 0, refused = 0, wrong = 0, odd_code = 0;
    capture_begin();
    for (long off = 0; fd >= 0 && off < len; off++) {
        unsigned char c = (unsigned char)(good[off] ^ (1u << (off % 8)));
        if (pwrite(fd, &c, 1, off) != 1) { perror(path); exit(2); }
        rc = tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err);
        if (rc == TB_OK) {
            const char *diff = state_diff(&s, &r);
            if (diff) {
                if (wrong++ < 10) printf("flip at byte %ld accepted with a different %s\n", off, diff);
            } else {
                accepted++;
                kept[off] = 1;
            }
            tb_sim_free(&r);
        } else if (rc == TB_EINVAL) {
            refused++;
        } else if (odd_code++ < 10) {
            printf("flip at byte %ld: rc %d (not \"bad input\"): %s\n", off, rc, err.msg);
        }
        if (pwrite(fd, &good[off], 1, off) != 1) { perror(path); exit(2); }
    }
    free(capture_end());
    CHECK(wrong == 0, "%ld flipped checkpoints accepted with a different state", wrong);
    CHECK(odd_code == 0, "%ld flipped checkpoints refused with a code other than TB_EINVAL", odd_code);
    CHECK(refused + accepted + wrong + odd_code == len, "%ld of %ld bytes flipped",
          refused + accepted + wrong + odd_code, len);
    printf("one bit flipped in each of the %ld bytes: %ld refused, %ld read back as the same state\n",
           len, refused, accepted);
    print_runs("bytes whose flip left the state unchanged", kept, good, len);
    /* Where those are: zero bytes of unused space (the ends of HDF5's
     * metadata blocks, and the free space after them), or bits of a zstd
     * frame that zstd does not read (the frame header's unused bit, bits of
     * its entropy-coded streams that decode to the same bytes: Fletcher32
     * and the state hash saw the same data). Anywhere else, metadata that
     * HDF5 does not checksum would be changing unseen. */
    unsigned char *chunk = calloc((size_t)len, 1);
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(fid >= 0 && H5Ovisit2(fid, H5_INDEX_NAME, H5_ITER_NATIVE, mark_chunks, chunk, H5O_INFO_BASIC) >= 0,
          "list the chunks of %s", path);
    if (fid >= 0) H5Fclose(fid);
    long in_unused = 0, in_chunk = 0, elsewhere = 0;
    for (long off = 0; off < len; off++) {
        if (!kept[off]) continue;
        if (chunk[off]) in_chunk++;
        else if (good[off] == 0) in_unused++;
        else if (elsewhere++ < 10) printf("flip of metadata byte %ld (0x%02x) went unseen\n", off, good[off]);
    }
    printf("unchanged: %ld in unused zero-filled space, %ld inside compressed chunks, %ld elsewhere\n",
           in_unused, in_chunk, elsewhere);
    CHECK(elsewhere == 0, "%ld flips of non-zero metadata bytes left the state as it was", elsewhere);
    free(chunk);

    /* cut at every length, longest first: every one refused */
    long cut_accepted = 0;
    for (long l = len - 1; fd >= 0 && l >= 0; l--) {
        if (ftruncate(fd, l) != 0) { perror(path); exit(2); }
        capture_begin();
        rc = tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err);
        free(capture_end());
        if (rc == TB_OK) {
            if (cut_accepted++ < 10) printf("checkpoint cut to %ld of %ld bytes accepted\n", l, len);
            tb_sim_free(&r);
        }
    }
    CHECK(cut_accepted == 0, "%ld truncated checkpoints accepted", cut_accepted);
    printf("cut at each of the %ld lengths 0..%ld: %ld accepted\n", len, len - 1, cut_accepted);
    if (fd >= 0) close(fd);
    H5garbage_collect();
    H5set_free_list_limits(0, 0, 0, 0, 0, 0);
    free(kept);
    free(good);
    tb_sim_free(&s);
}

int main(void)
{
    snprintf(tmproot, sizeof tmproot, "/tmp/tb_test_checkpoint_XXXXXX");
    if (!mkdtemp(tmproot)) {
        perror("mkdtemp");
        return 2;
    }
    /* HDF5's free lists recycle blocks, which would make the sanitizer
     * report a leak at the block's first allocation; without them it sees
     * HDF5's allocations as they are */
    H5set_free_list_limits(0, 0, 0, 0, 0, 0);
    CHECK(tb_h5zstd_register() == 0, "zstd filter registers");
    CHECK(tb_h5zstd_register() == 0, "zstd filter registers twice");
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);  /* the tests poke at broken files */

    tb_scene sc = make_scene();
    tb_sim s;
    make_sim(&s, &sc, 1000, 400, 1);
    CHECK(s.has_history && s.wall_u && s.plate_u[0] && s.plate_u[1], "the scene keeps histories");
    CHECK(s.pairs.n == 400, "pairs %lld", (long long)s.pairs.n);

    char first[4096];
    test_round_trip(&sc, &s, first, sizeof first);
    test_filters(first);
    test_reproducible(&s, first);
    test_fallback(&sc, &s);
    test_refusals(&sc, &s);
    test_handmade(&sc);
    test_prune(&s, &sc);
    test_write_failure(&sc, &s);
    test_edges(&sc);
    test_flip_every_byte(&sc);

    tb_sim_free(&s);
    if (!check_failures) rm_tree(tmproot);
    else fprintf(stderr, "files left in %s\n", tmproot);
    return check_report("test_checkpoint");
}
