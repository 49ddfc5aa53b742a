/* The zstd HDF5 filter (engine/io/h5zstd.c) on crafted chunks: the filter
 * function called directly on valid, short, long, truncated, trailing,
 * size-less and garbage frames, then through HDF5 on a file whose chunk was
 * replaced by such a frame (H5Dwrite_chunk), which must read as an error,
 * not as a chunk copied out of a short buffer. */
#include <hdf5.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zstd.h>

#include "check.h"
#include "h5zstd.h"

#define MARKER 0x54425a31u /* "TBZ1", as docs/output.md gives it */
#define N 1000             /* doubles per chunk */

static const H5Z_class2_t *cls(void)
{
    return (const H5Z_class2_t *)tb_h5zstd_class();
}

static void fill(double *v, size_t n, double seed)
{
    for (size_t i = 0; i < n; i++) v[i] = seed + 0.25 * (double)i;
}

/* A zstd frame of src[0..n) in a malloc'd buffer (what HDF5 hands the
 * filter); *len its length. with_size = 0: no content size in the header. */
static void *frame(const void *src, size_t n, int with_size, size_t *len)
{
    size_t cap = ZSTD_compressBound(n);
    void *out = malloc(cap);
    ZSTD_CCtx *c = ZSTD_createCCtx();
    ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, with_size);
    if (with_size) {
        *len = ZSTD_compress2(c, out, cap, src, n);
    } else {
        /* streaming without a pledged size leaves the header without it */
        ZSTD_inBuffer in = {src, n, 0};
        ZSTD_outBuffer o = {out, cap, 0};
        ZSTD_compressStream2(c, &o, &in, ZSTD_e_end);
        *len = o.pos;
    }
    ZSTD_freeCCtx(c);
    return out;
}

/* Runs the reverse filter on a copy of buf[0..len): its return, and the
 * output compared with want[0..wantlen) when it succeeds. */
static size_t unfilter(const unsigned *cd, size_t ncd, const void *bytes, size_t len,
                       const void *want, size_t wantlen, int *same)
{
    void *buf = malloc(len ? len : 1);
    memcpy(buf, bytes, len);
    size_t size = len;
    size_t r = cls()->filter(H5Z_FLAG_REVERSE, ncd, cd, len, &size, &buf);
    *same = r == wantlen && size >= r && want && memcmp(buf, want, wantlen) == 0;
    free(buf);
    return r;
}

static void test_direct(void)
{
    static double data[N + 8];
    fill(data, N + 8, 1.5);
    const size_t nb = N * sizeof(double);
    const unsigned cd_new[3] = {3, MARKER, (unsigned)nb}, cd_old[1] = {3};
    int same;
    size_t len;

    void *ok = frame(data, nb, 1, &len);
    CHECK(unfilter(cd_new, 3, ok, len, data, nb, &same) == nb && same, "valid frame decodes");
    CHECK(unfilter(cd_old, 1, ok, len, data, nb, &same) == nb && same,
          "valid frame decodes without a recorded size (files written before it)");
    CHECK(unfilter(NULL, 0, ok, len, data, nb, &same) == nb && same, "valid frame, no cd_values");

    /* truncated anywhere (header, block, last byte) */
    int trunc_ok = 1;
    for (size_t cut = 0; cut < len; cut++)
        if (unfilter(cd_new, 3, ok, cut, NULL, 0, &same) != 0) trunc_ok = 0;
    CHECK(trunc_ok, "every truncation of a valid frame fails");
    int trunc_old = 1;
    for (size_t cut = 0; cut < len; cut++)
        if (unfilter(cd_old, 1, ok, cut, NULL, 0, &same) != 0) trunc_old = 0;
    CHECK(trunc_old, "every truncation fails without a recorded size too");

    /* one byte of trailing junk, and two frames back to back */
    unsigned char *two = malloc(2 * len + 1);
    memcpy(two, ok, len);
    two[len] = 0;
    CHECK(unfilter(cd_new, 3, two, len + 1, NULL, 0, &same) == 0, "trailing byte fails");
    CHECK(unfilter(cd_old, 1, two, len + 1, NULL, 0, &same) == 0, "trailing byte fails (old cd)");
    memcpy(two + len, ok, len);
    CHECK(unfilter(cd_new, 3, two, 2 * len, NULL, 0, &same) == 0, "two frames fail");
    free(two);
    free(ok);

    /* a short frame: valid zstd, content 8 bytes short of the chunk */
    void *sh = frame(data, nb - 8, 1, &len);
    CHECK(unfilter(cd_new, 3, sh, len, NULL, 0, &same) == 0, "short frame fails");
    free(sh);
    sh = frame(data, 1, 1, &len);
    CHECK(unfilter(cd_new, 3, sh, len, NULL, 0, &same) == 0, "1-byte frame fails");
    free(sh);
    void *lo = frame(data, nb + 8, 1, &len);
    CHECK(unfilter(cd_new, 3, lo, len, NULL, 0, &same) == 0, "long frame fails");
    free(lo);

    /* no content size in the header */
    void *ns = frame(data, nb, 0, &len);
    CHECK(ZSTD_getFrameContentSize(ns, len) == ZSTD_CONTENTSIZE_UNKNOWN, "crafted size-less frame");
    CHECK(unfilter(cd_new, 3, ns, len, NULL, 0, &same) == 0, "frame without a content size fails");
    CHECK(unfilter(cd_old, 1, ns, len, NULL, 0, &same) == 0, "same without a recorded size");
    free(ns);

    /* garbage: a fixed pseudo-random byte stream, and zeros */
    unsigned char junk[4096];
    uint32_t x = 12345u;
    for (size_t i = 0; i < sizeof junk; i++) {
        x = x * 1664525u + 1013904223u;
        junk[i] = (unsigned char)(x >> 24);
    }
    CHECK(unfilter(cd_new, 3, junk, sizeof junk, NULL, 0, &same) == 0, "garbage fails");
    CHECK(unfilter(cd_old, 1, junk, sizeof junk, NULL, 0, &same) == 0, "garbage fails (old cd)");
    memset(junk, 0, sizeof junk);
    CHECK(unfilter(cd_new, 3, junk, sizeof junk, NULL, 0, &same) == 0, "zeros fail");

    /* a frame claiming more than any chunk (2 GiB), header only */
    /* by hand: magic, header byte (8-byte content size, single segment),
     * the size, then one empty last raw block */
    unsigned char big[16] = {0x28, 0xb5, 0x2f, 0xfd, 0xe0, 0, 0, 0, 0x80, 0, 0, 0, 0, 0x01, 0, 0};
    size_t hl = 16;
    CHECK(hl > 0 && ZSTD_getFrameContentSize(big, hl) == 1ULL << 31, "crafted 2 GiB header");
    CHECK(unfilter(cd_old, 1, big, hl, NULL, 0, &same) == 0, "2 GiB claim fails");
}

/* set_local records [level, marker, bytes at the filter's stage]. */
static void test_cd_values(const char *path)
{
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t dims[2] = {40, 3}, chunk[2] = {10, 3};
    hid_t sp = H5Screate_simple(2, dims, NULL), dcpl = H5Pcreate(H5P_DATASET_CREATE);
    unsigned level = 3;
    H5Pset_chunk(dcpl, 2, chunk);
    H5Pset_fletcher32(dcpl);
    H5Pset_shuffle(dcpl);
    H5Pset_filter(dcpl, TB_H5Z_FILTER_ZSTD, H5Z_FLAG_OPTIONAL, 1, &level);
    hid_t d = H5Dcreate2(f, "x", H5T_STD_I64LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    CHECK(d >= 0, "dataset created");
    hid_t p = H5Dget_create_plist(d);
    unsigned flags, cd[8] = {0};
    size_t ncd = 8;
    H5Pget_filter_by_id2(p, TB_H5Z_FILTER_ZSTD, &flags, &ncd, cd, 0, NULL, NULL);
    /* 10 x 3 int64 = 240 bytes, + 4 of Fletcher32 before zstd */
    CHECK(ncd == 3 && cd[0] == 3 && cd[1] == MARKER && cd[2] == 244,
          "cd_values %zu: %u %u %u", ncd, cd[0], cd[1], cd[2]);
    H5Pclose(p);
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(sp);
    H5Fclose(f);
}

/* A file whose only chunk is replaced by `bytes`; H5Dread's status. */
static herr_t read_with_chunk(const char *path, const void *bytes, size_t len, double *out)
{
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t dims = N;
    hid_t sp = H5Screate_simple(1, &dims, NULL), dcpl = H5Pcreate(H5P_DATASET_CREATE);
    unsigned level = 3;
    H5Pset_chunk(dcpl, 1, &dims);
    H5Pset_filter(dcpl, TB_H5Z_FILTER_ZSTD, 0, 1, &level);
    hid_t d = H5Dcreate2(f, "x", H5T_IEEE_F64LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    hsize_t off = 0;
    CHECK(d >= 0 && H5Dwrite_chunk(d, H5P_DEFAULT, 0, &off, len, bytes) >= 0, "chunk written");
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(sp);
    H5Fclose(f);
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    d = H5Dopen2(f, "x", H5P_DEFAULT);
    herr_t e;
    H5E_BEGIN_TRY { e = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out); } H5E_END_TRY;
    H5Dclose(d);
    H5Fclose(f);
    return e;
}

static void test_file(const char *path)
{
    static double data[N + 8], got[N];
    fill(data, N + 8, -7.0);
    size_t len;
    void *ok = frame(data, sizeof(double) * N, 1, &len);
    CHECK(read_with_chunk(path, ok, len, got) >= 0 && !memcmp(got, data, sizeof got),
          "a valid chunk reads back");
    free(ok);
    void *sh = frame(data, sizeof(double) * (N / 2), 1, &len);
    CHECK(read_with_chunk(path, sh, len, got) < 0, "a chunk of half a chunk's bytes is a read error");
    free(sh);
    void *lo = frame(data, sizeof(double) * (N + 8), 1, &len);
    CHECK(read_with_chunk(path, lo, len, got) < 0, "a chunk longer than a chunk is a read error");
    free(lo);
}

int main(void)
{
    CHECK(tb_h5zstd_register() == 0, "filter registers");
    char dir[] = "/tmp/test_h5zstd.XXXXXX";
    CHECK(mkdtemp(dir) != NULL, "temp folder");
    char path[64];
    snprintf(path, sizeof path, "%s/f.h5", dir);
    test_direct();
    test_cd_values(path);
    test_file(path);
    unlink(path);
    rmdir(dir);
    return check_report("test_h5zstd");
}
