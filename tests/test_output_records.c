/* The output records a checkpoint carries (engine/io/segment.c, ckpt_output.c):
 * segment names are formatted and parsed strictly; a recorded list is
 * refused for any bad name (one that could lead outside RUNDIR above all),
 * steps that disagree with the name, overlap, run backwards or pass the
 * checkpoint, or a bad checksum; the list and the diagnostics round-trip
 * exactly through a checkpoint; a checkpoint holding a bad record is
 * refused by name, with a fall back to the older one; and a flipped bit
 * anywhere in a checkpoint never yields different records. */
#include <dirent.h>
#include <fcntl.h>
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "checkpoint.h"
#include "scene_fixture.h"
#include "segment.h"
#include "state_hash.h"

/* HDF5 1.10.8 leaks a partly decoded object header when a corrupted one
 * fails its checksum (see test_checkpoint.c); the flip test provokes it. */
const char *__lsan_default_suppressions(void) __attribute__((used));
const char *__lsan_default_suppressions(void)
{
    return "leak:H5C_protect\nleak:libhdf5_serial.so\nleak:libhdf5.so\n";
}

static char tmproot[256];

static tb_segment rec(int64_t a, int64_t b, const char *sum)
{
    tb_segment g;
    memset(&g, 0, sizeof g);
    tb_segment_name(g.name, a, b);
    g.first_step = a;
    g.last_step = b;
    snprintf(g.checksum, sizeof g.checksum, "%s", sum);
    return g;
}

#define SUM "0123456789abcdef0123456789abcdef"

static void test_names(void)
{
    char name[64];
    int64_t a, b;
    CHECK(tb_segment_name(name, 1, 1503) && !strcmp(name, "seg-000000000001-000000001503.h5"), "%s", name);
    CHECK(tb_segment_parse_name(name, &a, &b) && a == 1 && b == 1503, "parse %s", name);
    CHECK(tb_segment_name(name, 0, 999999999999LL), "largest");
    CHECK(!tb_segment_name(name, 1, 1000000000000LL), "13 digits accepted");
    CHECK(!tb_segment_name(name, -1, 5), "negative accepted");
    static const char *const bad[] = {
        "seg-1-2.h5", "seg-000000000001-000000000002.h5x", "seg-000000000001-000000000002.H5",
        "../seg-000000000001-000000000002.h5", "seg-000000000001-00000000002/.h5",
        "seg-00000000000a-000000000002.h5", "seg-000000000001_000000000002.h5",
        "seg-0000000000001-000000000002.h5", "seg-+00000000001-000000000002.h5",
        "xseg-00000000001-000000000002.h5", "seg-000000000001-000000000002.h5/", "", ".seg-000000000001-000000000002.h5.tmp"};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++)
        CHECK(!tb_segment_parse_name(bad[k], &a, &b), "accepted \"%s\"", bad[k]);
}

static void test_validate(void)
{
    char why[512];
    tb_segment ok[3] = {rec(1, 1503, SUM), rec(1504, 3005, SUM), rec(4508, 6010, SUM)};
    CHECK(tb_segments_validate(ok, 3, 6010, why, sizeof why) == TB_OK, "%s", why);
    CHECK(tb_segments_validate(ok, 3, 7000, why, sizeof why) == TB_OK, "%s", why);
    CHECK(tb_segments_validate(NULL, 0, 0, why, sizeof why) == TB_OK, "empty list");

    struct { const char *what, *word; tb_segment g[2]; int64_t step; } bad[] = {
        {"past the checkpoint", "within", {rec(1, 1503, SUM), rec(1504, 3005, SUM)}, 3004},
        {"overlap", "not after", {rec(1, 1503, SUM), rec(1503, 3005, SUM)}, 4000},
        {"backwards", "not after", {rec(1504, 3005, SUM), rec(1, 1503, SUM)}, 4000},
        {"step 0", "within", {rec(1, 1503, SUM), rec(0, 3005, SUM)}, 4000},
        {"first > last", "within", {rec(1, 1503, SUM), rec(3005, 1504, SUM)}, 4000},
        {"upper-case checksum", "checksum", {rec(1, 1503, SUM), rec(1504, 3005, "0123456789ABCDEF0123456789abcdef")}, 4000},
        {"short checksum", "checksum", {rec(1, 1503, SUM), rec(1504, 3005, "0123")}, 4000},
        {"name outside RUNDIR", "not of the form", {rec(1, 1503, SUM), rec(1504, 3005, SUM)}, 4000},
        {"name and steps disagree", "disagree", {rec(1, 1503, SUM), rec(1504, 3005, SUM)}, 4000},
        {"absolute name", "not of the form", {rec(1, 1503, SUM), rec(1504, 3005, SUM)}, 4000},
        {"unterminated name", "not terminated", {rec(1, 1503, SUM), rec(1504, 3005, SUM)}, 4000},
    };
    strcpy(bad[7].g[1].name, "../../../../../etc/passwd");
    bad[8].g[1].last_step = 3006;
    strcpy(bad[9].g[1].name, "/tmp/seg-000000001504-000000003005.h5");
    memset(bad[10].g[1].name, 'a', sizeof bad[10].g[1].name);
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        why[0] = '\0';
        int rc = tb_segments_validate(bad[k].g, 2, bad[k].step, why, sizeof why);
        CHECK(rc == TB_EINVAL && strstr(why, bad[k].word) && strstr(why, "record 1"),
              "%s: rc %d, \"%s\"", bad[k].what, rc, why);
    }
}

/* A small state with three records and set diagnostics. */
static void make_state(tb_sim *s, const tb_scene *sc, int64_t step)
{
    fixture_sim(s, sc, 40, 1.0);
    for (int64_t p = 0; p < s->n; p++) {
        s->pos[p] = (tb_vec3){0.1 * (double)(p % 7) - 0.3, -2.0 + 0.05 * (double)p, 0.5 + 0.3 * (double)p};
        s->vel[p] = (tb_vec3){0.01 * (double)p, -0.02, 0.003 * (double)p};
    }
    s->step = step;
    s->work_wall = 123.456789;
    s->work_growth = -0.0;
    s->dissipated = 1e-300;
    s->max_overlap = 0.4206;
    s->sample_ref.valid = 1;
    s->sample_ref.step = step - 7;
    s->sample_ref.energy = -98765.4321;
    s->sample_ref.work_wall = 100.5;
    s->sample_ref.work_growth = 6541.55;
    s->sample_ref.dissipated = 3.25;
    tb_error err;
    tb_segment g[3] = {rec(1, 1503, SUM), rec(1504, 3005, "ffffffffffffffffffffffffffffffff"),
                       rec(3006, step, "00000000000000000000000000000000")};
    for (int k = 0; k < 3; k++) CHECK(tb_segment_append(s, &g[k], &err) == TB_OK, "append");
}

static int same_records(const tb_sim *a, const tb_sim *b)
{
    if (a->nsegments != b->nsegments) return 0;
    for (int64_t k = 0; k < a->nsegments; k++) {
        const tb_segment *x = &a->segments[k], *y = &b->segments[k];
        if (strcmp(x->name, y->name) || x->first_step != y->first_step ||
            x->last_step != y->last_step || strcmp(x->checksum, y->checksum))
            return 0;
    }
    return 1;
}

static int same_diagnostics(const tb_sim *a, const tb_sim *b)
{
    return !memcmp(&a->work_wall, &b->work_wall, sizeof a->work_wall) &&
           !memcmp(&a->work_growth, &b->work_growth, sizeof a->work_growth) &&
           !memcmp(&a->dissipated, &b->dissipated, sizeof a->dissipated) &&
           !memcmp(&a->max_overlap, &b->max_overlap, sizeof a->max_overlap) &&
           a->sample_ref.valid == b->sample_ref.valid && a->sample_ref.step == b->sample_ref.step &&
           !memcmp(&a->sample_ref.energy, &b->sample_ref.energy, sizeof(double)) &&
           !memcmp(&a->sample_ref.work_wall, &b->sample_ref.work_wall, sizeof(double)) &&
           !memcmp(&a->sample_ref.work_growth, &b->sample_ref.work_growth, sizeof(double)) &&
           !memcmp(&a->sample_ref.dissipated, &b->sample_ref.dissipated, sizeof(double));
}

static void rundir(char *out, size_t len, const char *name)
{
    snprintf(out, len, "%s/%s", tmproot, name);
    mkdir(out, 0777);
}

static void test_round_trip(const tb_scene *sc)
{
    char dir[512], path[4096];
    rundir(dir, sizeof dir, "trip");
    tb_sim s, r;
    tb_error err;
    make_state(&s, sc, 4000);
    CHECK(tb_checkpoint_write(&s, dir, path, sizeof path, &err) == TB_OK, "%s", err.msg);
    CHECK(tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err) == TB_OK, "%s", err.msg);
    CHECK(same_records(&s, &r), "segment records differ after the round trip");
    CHECK(same_diagnostics(&s, &r), "diagnostics differ after the round trip");
    tb_sim_free(&r);

    /* no records, no reference */
    s.nsegments = 0;
    s.sample_ref.valid = 0;
    s.step = 4100;
    CHECK(tb_checkpoint_write(&s, dir, path, sizeof path, &err) == TB_OK, "%s", err.msg);
    CHECK(tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err) == TB_OK, "%s", err.msg);
    CHECK(r.nsegments == 0 && r.sample_ref.valid == 0 && r.work_wall == s.work_wall, "empty round trip");
    tb_sim_free(&r);
    tb_sim_free(&s);
}

static hid_t memory_type(void)
{
    hid_t name = H5Tcopy(H5T_C_S1), sum = H5Tcopy(H5T_C_S1);
    H5Tset_size(name, 64);
    H5Tset_size(sum, 33);
    hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(tb_segment));
    H5Tinsert(t, "name", offsetof(tb_segment, name), name);
    H5Tinsert(t, "first_step", offsetof(tb_segment, first_step), H5T_NATIVE_INT64);
    H5Tinsert(t, "last_step", offsetof(tb_segment, last_step), H5T_NATIVE_INT64);
    H5Tinsert(t, "checksum", offsetof(tb_segment, checksum), sum);
    H5Tclose(name);
    H5Tclose(sum);
    return t;
}

/* Rewrites record 1 of the checkpoint's /output/segments in place. */
static int poke_record(const char *path, const char *name)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0) return -1;
    hid_t d = H5Dopen2(f, "/output/segments", H5P_DEFAULT);
    hid_t mt = memory_type();
    tb_segment g[8];   /* the tests' tables hold at most 4 */
    hid_t sp = d >= 0 ? H5Dget_space(d) : -1;
    int rc = sp >= 0 && H5Sget_simple_extent_npoints(sp) <= 8 && H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, g) >= 0 ? 0 : -1;
    if (!rc) {
        memset(g[1].name, 0, sizeof g[1].name);
        snprintf(g[1].name, sizeof g[1].name, "%s", name);
        rc = H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, g) >= 0 ? 0 : -1;
    }
    H5Tclose(mt);
    if (sp >= 0) H5Sclose(sp);
    if (d >= 0) H5Dclose(d);
    H5Fclose(f);
    return rc;
}

static void test_bad_record(const tb_scene *sc)
{
    char dir[512], older[4096], newer[4096];
    rundir(dir, sizeof dir, "bad");
    tb_sim s, r;
    tb_error err;
    make_state(&s, sc, 4000);
    CHECK(tb_checkpoint_write(&s, dir, older, sizeof older, &err) == TB_OK, "%s", err.msg);
    tb_segment g = rec(4001, 5000, SUM);
    CHECK(tb_segment_append(&s, &g, &err) == TB_OK, "append");
    s.step = 5000;
    CHECK(tb_checkpoint_write(&s, dir, newer, sizeof newer, &err) == TB_OK, "%s", err.msg);
    CHECK(poke_record(newer, "../../../../etc/passwd") == 0, "poke");
    CHECK(tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err) == TB_OK, "fallback: %s", err.msg);
    CHECK(r.step == 4000 && r.nsegments == 3, "fell back to step %lld, %lld records", (long long)r.step,
          (long long)r.nsegments);
    tb_sim_free(&r);
    unlink(older);
    int rc = tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err);
    CHECK(rc == TB_EINVAL && strstr(err.msg, "ckpt-000000005000.h5") && strstr(err.msg, "/output/segments") &&
          strstr(err.msg, "etc/passwd"), "rc %d: %s", rc, err.msg);
    if (rc == TB_OK) tb_sim_free(&r);
    tb_sim_free(&s);
}

static unsigned char *slurp(const char *path, long *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    *len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)*len);
    if (b && fread(b, 1, (size_t)*len, f) != (size_t)*len) { free(b); b = NULL; }
    fclose(f);
    return b;
}

static void spit(const char *path, const unsigned char *b, long len)
{
    FILE *f = fopen(path, "wb");
    if (!f) return;
    fwrite(b, 1, (size_t)len, f);
    fclose(f);
}

/* Every k-th byte flipped in turn (TB_FUZZ_STRIDE=1: all): an accepted
 * checkpoint has the records and diagnostics that were written. */
static void test_flips(const tb_scene *sc)
{
    char dir[512], path[4096];
    rundir(dir, sizeof dir, "flip");
    tb_sim s;
    tb_error err;
    make_state(&s, sc, 4000);
    CHECK(tb_checkpoint_write(&s, dir, path, sizeof path, &err) == TB_OK, "%s", err.msg);
    long len = 0;
    unsigned char *good = slurp(path, &len);
#ifdef __SANITIZE_ADDRESS__
    long stride = 23;
#else
    long stride = 5;
#endif
    if (getenv("TB_FUZZ_STRIDE")) stride = atol(getenv("TB_FUZZ_STRIDE"));
    if (stride < 1) stride = 1;
    long accepted = 0, refused = 0, wrong = 0;
    fflush(stderr);
    int saved = dup(2), null = open("/dev/null", O_WRONLY);
    for (long off = 0; good && off < len; off += stride) {
        unsigned char *b = malloc((size_t)len);
        memcpy(b, good, (size_t)len);
        b[off] ^= (unsigned char)(1u << ((off / stride) % 8));
        spit(path, b, len);
        free(b);
        tb_sim r;
        dup2(null, 2);   /* the refusal warnings */
        int rc = tb_checkpoint_read_latest(&r, dir, sc, NULL, 0, &err);
        fflush(stderr);
        dup2(saved, 2);
        if (rc == TB_OK) {
            accepted++;
            if (!same_records(&s, &r) || !same_diagnostics(&s, &r)) {
                wrong++;
                fprintf(stderr, "flip at %ld accepted different records or diagnostics\n", off);
            }
            tb_sim_free(&r);
        } else {
            refused++;
        }
    }
    close(null);
    close(saved);
    CHECK(good != NULL, "cannot read %s", path);
    CHECK(wrong == 0, "%ld flips accepted with different records", wrong);
    printf("flipped one bit in %ld of %ld bytes: %ld refused, %ld accepted (records unchanged)\n",
           accepted + refused, len, refused, accepted);
    free(good);
    tb_sim_free(&s);
}

static void remove_tree(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (e->d_type == DT_DIR) remove_tree(p);
        else unlink(p);
    }
    closedir(d);
    rmdir(dir);
}

int main(void)
{
    snprintf(tmproot, sizeof tmproot, "/tmp/tb_test_output_records_XXXXXX");
    if (!mkdtemp(tmproot)) { perror("mkdtemp"); return 2; }
    H5set_free_list_limits(0, 0, 0, 0, 0, 0);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    tb_scene sc = fixture_scene(24.0, 16.0, 0.2, 5.0, 0.002);
    test_names();
    test_validate();
    test_round_trip(&sc);
    test_bad_record(&sc);
    test_flips(&sc);
    if (!getenv("TB_KEEP")) remove_tree(tmproot);
    else printf("kept %s\n", tmproot);
    return check_report("test_output_records");
}
