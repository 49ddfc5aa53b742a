/* The zstd HDF5 filter (engine/h5zstd.c), called as HDF5 calls it, on
 * arbitrary chunk bytes. Byte 0 picks the direction:
 *   even: decompress the rest as a stored chunk (what a damaged file gives):
 *         it may fail (0), never crash, and never return more than its
 *         buffer holds;
 *   odd:  compress the rest at level byte 1 and decompress it again: the
 *         round trip must give the bytes back. */
#include <hdf5.h>
#include <string.h>

#include "fuzz_common.h"
#include "h5zstd.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static H5Z_func_t filter;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    const H5Z_class2_t *cls = tb_h5zstd_class();
    filter = cls->filter;
    return 0;
}

/* A chunk buffer as HDF5 hands it over: allocated, owned by the filter. */
static void *chunk_copy(const uint8_t *data, size_t n)
{
    void *b = malloc(n ? n : 1);
    if (b && n) memcpy(b, data, n);
    return b;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2) return 0;
    int compress = data[0] & 1;
    unsigned level = data[1];
    const uint8_t *body = data + 2;
    size_t n = size - 2;
    if (n == 0) return 0;
    void *buf = chunk_copy(body, n);
    if (!buf) return 0;
    size_t buf_size = n;
    if (!compress) {
        size_t got = filter(H5Z_FLAG_REVERSE, 0, NULL, n, &buf_size, &buf);
        if (got > buf_size) abort();
        if (got) memset(buf, 0, got);   /* ASan: every byte it claims is ours */
        free(buf);
        return 0;
    }
    unsigned cd[1] = {level};
    size_t len = filter(0, 1, cd, n, &buf_size, &buf);
    if (len == 0) {   /* optional filter: HDF5 stores the chunk as it was */
        if (memcmp(buf, body, n) != 0) abort();
        free(buf);
        return 0;
    }
    if (len > buf_size) abort();
    size_t got = filter(H5Z_FLAG_REVERSE, 1, cd, len, &buf_size, &buf);
    if (got != n || memcmp(buf, body, n) != 0) abort();
    free(buf);
    return 0;
}
