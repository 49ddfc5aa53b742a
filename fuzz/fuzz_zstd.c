/* The zstd HDF5 filter (engine/io/h5zstd.c), called as HDF5 calls it, on
 * arbitrary chunk bytes and arbitrary cd_values (a damaged file's filter
 * message gives both). Input layout:
 *   byte 0      bit 0: direction; bits 1-2: how many cd_values (0..3)
 *   bytes 1-12  cd_values[0..2], little-endian (cd_values[0] is the level)
 *   the rest    the chunk
 * Decompress (bit 0 clear): the chunk as stored; the filter may fail (0),
 *   must not crash, and must not claim more bytes than its buffer holds.
 * Round trip (bit 0 set): compress the chunk at level cd_values[0] and
 *   decompress it again with that level alone (what every writer records):
 *   the bytes must come back. */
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

#define HEADER 13

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size <= HEADER) return 0;
    int round_trip = data[0] & 1;
    size_t ncd = (data[0] >> 1) & 3;
    unsigned cd[3];
    for (int k = 0; k < 3; k++)
        cd[k] = (unsigned)data[1 + 4 * k] | (unsigned)data[2 + 4 * k] << 8 |
                (unsigned)data[3 + 4 * k] << 16 | (unsigned)data[4 + 4 * k] << 24;
    const uint8_t *body = data + HEADER;
    size_t n = size - HEADER;

    /* a chunk buffer as HDF5 hands it over: allocated, owned by the filter */
    void *buf = malloc(n);
    if (!buf) return 0;
    memcpy(buf, body, n);
    size_t buf_size = n;
    if (!round_trip) {
        size_t got = filter(H5Z_FLAG_REVERSE, ncd, cd, n, &buf_size, &buf);
        if (got > buf_size) abort();
        if (got) memset(buf, 0, got);   /* ASan: every byte it claims is ours */
        free(buf);
        return 0;
    }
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
