/* The zstd HDF5 filter, id 32015 (the id registered with The HDF Group for
 * Zstandard), in-process. Each chunk is one plain zstd frame with its content
 * size in the frame header, exactly what the HDF5Plugin-Zstandard filter
 * shipped by hdf5plugin writes and reads, so h5py + hdf5plugin read our files
 * and we read theirs.
 *
 * The filter must never crash on a corrupted chunk: it returns 0 (HDF5's
 * "filter failed") for anything but exactly one zstd frame whose content
 * size is known, bounded and what it decompresses to, and HDF5 turns that
 * into a read error. HDF5 itself does not check that a filter returned a
 * whole chunk: it copies a full chunk out of whatever buffer it gets back.
 * So at dataset creation (set_local) the filter records the byte size a
 * chunk has at its stage of the pipeline in cd_values (below), and on read
 * a frame of any other size fails. */
#include "h5zstd.h"

#include <hdf5.h>
#include <limits.h>
#include <stdlib.h>
#include <zstd.h>

/* No chunk we write comes near this (65536 rows x 24 bytes); a frame that
 * claims more is corrupted, and must not make us allocate it. */
#define TB_ZSTD_MAX_CHUNK (1ULL << 30)

/* cd_values: [0] the level (what hdf5plugin's filter reads; it ignores the
 * rest), [1] this marker, [2] the chunk's byte size as the filter sees it.
 * Files written before the marker existed (and by other writers) have only
 * [0]: their frames are checked for everything but the chunk size. */
#define TB_ZSTD_CD_MARKER 0x54425a31u /* "TBZ1" */
#define TB_ZSTD_CD_COUNT 3

/* The chunk size cd_values records, or 0 if none. */
static size_t recorded_chunk_size(size_t cd_nelmts, const unsigned int cd_values[])
{
    if (cd_nelmts < TB_ZSTD_CD_COUNT || cd_values[1] != TB_ZSTD_CD_MARKER) return 0;
    return (size_t)cd_values[2];
}

/* Decodes one frame of `claimed` bytes into a buffer grown as output
 * arrives: a header may claim up to 1 GiB in 13 bytes, and a buffer of the
 * claimed size would be allocated before the frame is found short. The
 * buffer is at most 64 times the input (or 4 KiB) or twice what the frame
 * has really produced. Its last size is claimed + 1, so that a frame that
 * would produce more than it claims shows it. NULL unless the frame
 * decodes to exactly `claimed` bytes, using all of its input. */
static void *decode_frame(const void *src, size_t nbytes, size_t claimed, size_t *got)
{
    const size_t last = claimed + 1;
    /* a chunk rarely compresses beyond 64x: the common case is one allocation */
    size_t cap = nbytes < last / 64 ? 64 * nbytes : last;
    if (cap < 4096) cap = last < 4096 ? last : 4096;
    ZSTD_DCtx *dctx = ZSTD_createDCtx();
    unsigned char *out = dctx ? malloc(cap) : NULL;
    ZSTD_inBuffer in = {src, nbytes, 0};
    ZSTD_outBuffer ob = {out, cap, 0};
    int ok = out != NULL;
    while (ok) {
        size_t left = ZSTD_decompressStream(dctx, &ob, &in);
        if (ZSTD_isError(left) || ob.pos > claimed) ok = 0;
        else if (left == 0) break;                          /* the frame is complete */
        else if (ob.pos < ob.size) ok = in.pos < in.size;   /* else: input ends mid-frame */
        else {
            size_t grow = ob.size > last / 2 ? last : 2 * ob.size;
            unsigned char *bigger = realloc(out, grow);
            if (!bigger) ok = 0;
            else { out = bigger; ob.dst = out; ob.size = grow; }
        }
    }
    ZSTD_freeDCtx(dctx);
    if (!ok || ob.pos != claimed || in.pos != nbytes) {
        free(out);
        return NULL;
    }
    *got = ob.pos;
    return out;
}

static size_t zstd_decompress_chunk(size_t cd_nelmts, const unsigned int cd_values[],
                                    size_t nbytes, size_t *buf_size, void **buf)
{
    if (*buf_size < nbytes) return 0;
    /* exactly one frame, no trailing bytes */
    size_t framed = ZSTD_findFrameCompressedSize(*buf, nbytes);
    if (ZSTD_isError(framed) || framed != nbytes) return 0;
    unsigned long long size = ZSTD_getFrameContentSize(*buf, nbytes);
    if (size == ZSTD_CONTENTSIZE_UNKNOWN || size == ZSTD_CONTENTSIZE_ERROR ||
        size == 0 || size > TB_ZSTD_MAX_CHUNK)
        return 0;
    size_t want = recorded_chunk_size(cd_nelmts, cd_values);
    if (want && size != want) return 0;
    size_t got = 0;
    void *out = decode_frame(*buf, nbytes, (size_t)size, &got);
    if (!out) return 0;  /* HDF5 still owns (and frees) *buf */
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
    if (flags & H5Z_FLAG_REVERSE)
        return zstd_decompress_chunk(cd_nelmts, cd_values, nbytes, buf_size, buf);
    return zstd_compress_chunk(cd_nelmts, cd_values, nbytes, buf_size, buf);
}

/* The byte size of a chunk when it reaches this filter: the chunk's
 * elements times the element size, plus 4 for each Fletcher32 before us
 * (shuffle keeps the size). 0 when it cannot be known: a variable-length or
 * reference type (the chunk holds heap ids), a filter before us that
 * changes the size unpredictably, or a size beyond the cap. */
static unsigned long long chunk_size_here(hid_t dcpl, hid_t type)
{
    if (H5Tdetect_class(type, H5T_VLEN) != 0 || H5Tis_variable_str(type) != 0 ||
        H5Tdetect_class(type, H5T_REFERENCE) != 0)
        return 0;
    hsize_t dims[H5S_MAX_RANK];
    int rank = H5Pget_chunk(dcpl, H5S_MAX_RANK, dims);
    size_t esize = H5Tget_size(type);
    if (rank < 1 || esize == 0) return 0;
    unsigned long long n = esize;
    for (int k = 0; k < rank; k++) {
        if (dims[k] == 0 || n > TB_ZSTD_MAX_CHUNK / dims[k]) return 0;
        n *= dims[k];
    }
    int nf = H5Pget_nfilters(dcpl);
    for (int k = 0; k < nf; k++) {
        unsigned fl;
        size_t ncd = 0;
        H5Z_filter_t id = H5Pget_filter2(dcpl, (unsigned)k, &fl, &ncd, NULL, 0, NULL, NULL);
        if (id == (H5Z_filter_t)TB_H5Z_FILTER_ZSTD) return n <= TB_ZSTD_MAX_CHUNK ? n : 0;
        if (id == H5Z_FILTER_FLETCHER32) n += 4;
        else if (id != H5Z_FILTER_SHUFFLE) return 0;
    }
    return 0;
}

/* At dataset creation: cd_values become [level, marker, chunk size]. */
static herr_t zstd_set_local(hid_t dcpl, hid_t type, hid_t space)
{
    (void)space;
    unsigned flags, cd[TB_ZSTD_CD_COUNT] = {0};
    size_t ncd = TB_ZSTD_CD_COUNT;
    if (H5Pget_filter_by_id2(dcpl, (H5Z_filter_t)TB_H5Z_FILTER_ZSTD, &flags, &ncd, cd, 0, NULL,
                             NULL) < 0)
        return -1;
    unsigned long long size = chunk_size_here(dcpl, type);
    if (size == 0 || size > UINT_MAX) return 1;  /* nothing to record: checked without it */
    unsigned out[TB_ZSTD_CD_COUNT] = {ncd > 0 ? cd[0] : (unsigned)ZSTD_CLEVEL_DEFAULT,
                                      TB_ZSTD_CD_MARKER, (unsigned)size};
    return H5Pmodify_filter(dcpl, (H5Z_filter_t)TB_H5Z_FILTER_ZSTD, flags, TB_ZSTD_CD_COUNT, out) < 0
               ? -1 : 1;
}

static const H5Z_class2_t tb_zstd_class = {
    .version = H5Z_CLASS_T_VERS,
    .id = (H5Z_filter_t)TB_H5Z_FILTER_ZSTD,
    .encoder_present = 1,
    .decoder_present = 1,
    .name = "zstd",
    .can_apply = NULL,
    .set_local = zstd_set_local,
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
