/* The zstd HDF5 filter, id 32015 (the id registered with The HDF Group for
 * Zstandard), in-process. Each chunk is one plain zstd frame with its content
 * size in the frame header, exactly what the HDF5Plugin-Zstandard filter
 * shipped by hdf5plugin writes and reads, so h5py + hdf5plugin read our files
 * and we read theirs.
 *
 * The filter must never crash on a corrupted chunk: it returns 0 (HDF5's
 * "filter failed") for a frame whose size is unknown, absurd or does not
 * match what it decompresses to, and HDF5 turns that into a read error. */
#include "h5zstd.h"

#include <hdf5.h>
#include <stdlib.h>
#include <zstd.h>

/* No chunk we write comes near this (65536 rows x 24 bytes); a frame that
 * claims more is corrupted, and must not make us allocate it. */
#define TB_ZSTD_MAX_CHUNK (1ULL << 30)

static size_t zstd_decompress_chunk(size_t nbytes, size_t *buf_size, void **buf)
{
    unsigned long long size = ZSTD_getFrameContentSize(*buf, nbytes);
    if (size == ZSTD_CONTENTSIZE_UNKNOWN || size == ZSTD_CONTENTSIZE_ERROR ||
        size == 0 || size > TB_ZSTD_MAX_CHUNK)
        return 0;
    void *out = malloc((size_t)size);
    if (!out) return 0;
    size_t got = ZSTD_decompress(out, (size_t)size, *buf, nbytes);
    if (ZSTD_isError(got) || got != size) {
        free(out);
        return 0;  /* HDF5 still owns (and frees) *buf */
    }
    free(*buf);
    *buf = out;
    *buf_size = (size_t)size;
    return got;
}

static size_t zstd_compress_chunk(size_t cd_nelmts, const unsigned int cd_values[],
                                  size_t nbytes, size_t *buf_size, void **buf)
{
    /* the level travels as an unsigned cd_value; negative levels wrap */
    int level = cd_nelmts > 0 ? (int)cd_values[0] : ZSTD_CLEVEL_DEFAULT;
    if (level < ZSTD_minCLevel()) level = ZSTD_minCLevel();
    if (level > ZSTD_maxCLevel()) level = ZSTD_maxCLevel();

    size_t bound = ZSTD_compressBound(nbytes);
    if (ZSTD_isError(bound)) return 0;
    void *out = malloc(bound);
    if (!out) return 0;
    size_t len = ZSTD_compress(out, bound, *buf, nbytes, level);
    if (ZSTD_isError(len) || len == 0) {
        free(out);
        return 0;  /* the filter is optional: HDF5 stores the chunk as is */
    }
    free(*buf);
    *buf = out;
    *buf_size = bound;
    return len;
}

static size_t zstd_filter(unsigned int flags, size_t cd_nelmts, const unsigned int cd_values[],
                          size_t nbytes, size_t *buf_size, void **buf)
{
    if (!buf || !*buf || !buf_size || nbytes == 0) return 0;
    if (flags & H5Z_FLAG_REVERSE) return zstd_decompress_chunk(nbytes, buf_size, buf);
    return zstd_compress_chunk(cd_nelmts, cd_values, nbytes, buf_size, buf);
}

static const H5Z_class2_t tb_zstd_class = {
    .version = H5Z_CLASS_T_VERS,
    .id = (H5Z_filter_t)TB_H5Z_FILTER_ZSTD,
    .encoder_present = 1,
    .decoder_present = 1,
    .name = "zstd",
    .can_apply = NULL,
    .set_local = NULL,
    .filter = zstd_filter,
};

/* Always registers our class. H5Zregister replaces an earlier entry with the
 * same id, so calling this again is harmless (idempotent). We deliberately do
 * not ask H5Zfilter_avail first: for an id not yet registered it searches
 * HDF5_PLUGIN_PATH and registers whatever zstd plugin it finds there, and the
 * common one (HDF5Plugin-Zstandard) does not check the frame before
 * decompressing, so a corrupted chunk could crash us. H5Zfilter_avail is
 * used afterwards only to confirm the registration took. */
int tb_h5zstd_register(void)
{
    if (H5Zregister(&tb_zstd_class) < 0) return -1;
    return H5Zfilter_avail(TB_H5Z_FILTER_ZSTD) > 0 ? 0 : -1;
}

const void *tb_h5zstd_class(void)
{
    return &tb_zstd_class;
}
