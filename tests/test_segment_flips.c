/* The segment content checksum (engine/io/segment.c) against every byte of a
 * small segment flipped in turn (tests/fixtures/segment-small.h5, written
 * by `tumbler advance` with tests/fixtures/tiny.scene, --steps 200): the
 * clean file verifies against its own checksum, and a flipped file is
 * either refused (unreadable, or another checksum) or reads back, through a
 * dump written here independently of segment.c (links, object kinds,
 * types, shapes, raw data and attributes as HDF5 stores them), exactly as
 * the clean file does. No flip may be accepted with different content. */
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "segment.h"

/* HDF5 1.10.8 leaks a partly decoded object header when a corrupted one
 * fails its checksum (see test_checkpoint.c); the flips provoke it. */
const char *__lsan_default_suppressions(void) __attribute__((used));
const char *__lsan_default_suppressions(void)
{
    return "leak:H5C_protect\nleak:libhdf5_serial.so\nleak:libhdf5.so\n";
}

/* ------------------------------------------------ the independent dump */

typedef struct dump {
    unsigned char *b;
    size_t n, cap;
    int bad;
} dump;

static void put(dump *d, const void *p, size_t n)
{
    if (d->n + n > d->cap) {
        size_t cap = (d->cap ? 2 * d->cap : 4096) + n;
        unsigned char *b = realloc(d->b, cap);
        if (!b) { d->bad = 1; return; }
        d->b = b;
        d->cap = cap;
    }
    memcpy(d->b + d->n, p, n);
    d->n += n;
}

static void put_str(dump *d, const char *s)
{
    put(d, s, strlen(s) + 1);
}

/* A type as HDF5 encodes it, a dataspace as its npoints and dims. */
static void put_type_space(dump *d, hid_t ty, hid_t sp)
{
    size_t n = 0;
    if (H5Tencode(ty, NULL, &n) < 0 || n == 0) { d->bad = 1; return; }
    unsigned char *t = malloc(n);
    if (!t || H5Tencode(ty, t, &n) < 0) d->bad = 1;
    else put(d, t, n);
    free(t);
    hsize_t dims[H5S_MAX_RANK];
    int rank = H5Sget_simple_extent_ndims(sp);
    hssize_t np = H5Sget_simple_extent_npoints(sp);
    if (rank < 0 || np < 0 || H5Sget_simple_extent_dims(sp, dims, NULL) != rank) { d->bad = 1; return; }
    put(d, &np, sizeof np);
    put(d, &rank, sizeof rank);
    put(d, dims, (size_t)rank * sizeof *dims);
}

static herr_t dump_attr(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)info;
    dump *d = data;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    hid_t ty = a >= 0 ? H5Aget_type(a) : -1, sp = a >= 0 ? H5Aget_space(a) : -1;
    if (a < 0 || ty < 0 || sp < 0) { d->bad = 1; goto done; }
    put_str(d, name);
    put_type_space(d, ty, sp);
    hssize_t np = H5Sget_simple_extent_npoints(sp);
    if (np < 0 || np > 4096) { d->bad = 1; goto done; }
    if (H5Tis_variable_str(ty) > 0) {
        char **s = calloc((size_t)np + 1, sizeof *s);
        if (!s || H5Aread(a, ty, s) < 0) d->bad = 1;
        for (hssize_t k = 0; s && !d->bad && k < np; k++) put_str(d, s[k] ? s[k] : "(null)");
        if (s && !d->bad) H5Dvlen_reclaim(ty, sp, H5P_DEFAULT, s);
        free(s);
    } else {
        size_t n = (size_t)np * H5Tget_size(ty);
        unsigned char *v = malloc(n + 1);
        if (!v || H5Aread(a, ty, v) < 0) d->bad = 1;
        else put(d, v, n);
        free(v);
    }
done:
    if (sp >= 0) H5Sclose(sp);
    if (ty >= 0) H5Tclose(ty);
    if (a >= 0) H5Aclose(a);
    return d->bad ? -1 : 0;
}

static void dump_attrs(dump *d, hid_t obj)
{
    hsize_t idx = 0;
    if (H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, dump_attr, d) < 0) d->bad = 1;
}

static void dump_dataset(dump *d, hid_t ds)
{
    hid_t ty = H5Dget_type(ds), sp = H5Dget_space(ds);
    if (ty < 0 || sp < 0) { d->bad = 1; goto done; }
    put_type_space(d, ty, sp);
    hssize_t np = H5Sget_simple_extent_npoints(sp);
    size_t n = np < 0 || np > (1 << 24) ? 0 : (size_t)np * H5Tget_size(ty);
    if (np < 0 || np > (1 << 24)) { d->bad = 1; goto done; }
    unsigned char *v = malloc(n + 1);
    if (!v || (n && H5Dread(ds, ty, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0)) d->bad = 1;
    else put(d, v, n);
    free(v);
done:
    if (sp >= 0) H5Sclose(sp);
    if (ty >= 0) H5Tclose(ty);
}

static herr_t dump_link(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    dump *d = data;
    put_str(d, name);
    put(d, &info->type, sizeof info->type);
    if (info->type != H5L_TYPE_HARD) {
        char target[1024] = {0};
        if (H5Lget_val(g, name, target, sizeof target - 1, H5P_DEFAULT) < 0) d->bad = 1;
        put(d, target, sizeof target);
        return d->bad ? -1 : 0;
    }
    hid_t o = H5Oopen(g, name, H5P_DEFAULT);
    if (o < 0) { d->bad = 1; return -1; }
    H5I_type_t kind = H5Iget_type(o);
    put(d, &kind, sizeof kind);
    if (kind == H5I_DATASET) dump_dataset(d, o);
    dump_attrs(d, o);
    H5Oclose(o);
    return d->bad ? -1 : 0;
}

/* The dump of the file at path; d->bad if anything in it did not read. */
static void dump_file(dump *d, const char *path)
{
    memset(d, 0, sizeof *d);
    hid_t f;
    H5E_BEGIN_TRY {
        f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
        if (f < 0) {
            d->bad = 1;
        } else {
            dump_attrs(d, f);
            hsize_t idx = 0;
            if (!d->bad && H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, dump_link, d) < 0) d->bad = 1;
            (void)idx;
            H5Fclose(f);
        }
    } H5E_END_TRY;
}

/* ------------------------------------------------------------- the test */

static unsigned char *slurp(const char *path, long *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    *len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)*len);
    if (b && fread(b, 1, (size_t)*len, f) != (size_t)*len) {
        free(b);
        b = NULL;
    }
    fclose(f);
    return b;
}

static void spit(const char *path, const unsigned char *b, long len)
{
    FILE *f = fopen(path, "wb");
    CHECK(f && fwrite(b, 1, (size_t)len, f) == (size_t)len, "write %s", path);
    if (f) fclose(f);
}

int main(void)
{
    const char *src = getenv("SRC");
    CHECK(src != NULL, "SRC set (by ctest)");
    if (!src) return check_report("test_segment_flips");
    char fixture[4096], dir[] = "/tmp/test_segment_flips.XXXXXX", path[128];
    snprintf(fixture, sizeof fixture, "%s/tests/fixtures/segment-small.h5", src);
    long len = 0;
    unsigned char *clean = slurp(fixture, &len);
    CHECK(clean != NULL && len > 1000, "read %s", fixture);
    CHECK(mkdtemp(dir) != NULL, "temp folder");
    if (!clean) return check_report("test_segment_flips");
    snprintf(path, sizeof path, "%s/seg-000000000001-000000000200.h5", dir);
    spit(path, clean, len);

    char ref[33], hex[33], why[600];
    int match = -1;
    tb_segment_probe probe;
    CHECK(tb_segment_inspect(path, 1, 200, ref, &probe, why, sizeof why) == 0, "clean: %s", why);
    CHECK(tb_segment_verify(path, 1, 200, ref, hex, &match, NULL, why, sizeof why) == 0 && match == 2,
          "clean file verifies against its checksum (match %d): %s", match, why);
    dump want;
    dump_file(&want, path);
    CHECK(!want.bad && want.n > 1000, "clean file dumps (%zu bytes)", want.n);

    long refused = 0, same = 0, different = 0;
    unsigned char *b = malloc((size_t)len);
    for (long i = 0; b && i < len; i++) {
        memcpy(b, clean, (size_t)len);
        b[i] ^= 0xff;
        spit(path, b, len);
        int rc = tb_segment_verify(path, 1, 200, ref, hex, &match, NULL, why, sizeof why);
        if (rc != 0 || match != 2) {
            refused++;
            continue;
        }
        dump got;
        dump_file(&got, path);
        if (!got.bad && got.n == want.n && !memcmp(got.b, want.b, want.n)) {
            same++;
        } else {
            different++;
            if (different <= 5)
                fprintf(stderr, "byte %ld flipped: accepted, yet it reads differently%s\n", i,
                        got.bad ? " (parts do not read)" : "");
        }
        free(got.b);
    }
    printf("%ld bytes flipped: %ld refused, %ld accepted with the same content, %ld accepted "
           "with different content\n", len, refused, same, different);
    CHECK(different == 0, "%ld flips accepted as different content", different);
    CHECK(refused > len / 2, "only %ld of %ld flips refused", refused, len);
    spit(path, clean, len);
    CHECK(tb_segment_verify(path, 1, 200, ref, hex, &match, NULL, why, sizeof why) == 0 && match == 2,
          "the restored file verifies again");
    free(b);
    free(want.b);
    free(clean);
    unlink(path);
    rmdir(dir);
    return check_report("test_segment_flips");
}
