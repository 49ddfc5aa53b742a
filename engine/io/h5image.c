#include "h5image.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fault.h"
#include "h5util.h"

/* The core driver hands its buffer back through these callbacks. At file
 * close, instead of freeing it, we keep it: it then holds the complete file,
 * superblock and checksums final (an image taken while the file is open has
 * a superblock that is not). The buffer may be larger than the file: its
 * length is the file's end of allocation, read just before the close. The
 * size of the buffer is tracked so that nothing reads beyond it. */
typedef struct capture {
    void *last;        /* the buffer the driver allocated last, and its size */
    size_t last_size;
    void *buf;         /* kept at close */
    size_t buf_size;   /* its allocated size */
    size_t len;        /* the file's length in it (tb_h5image_close) */
} capture;

static void *cb_malloc(size_t size, H5FD_file_image_op_t op, void *udata)
{
    (void)op;
    capture *c = udata;
    void *p = malloc(size);
    if (p && c) {
        c->last = p;
        c->last_size = size;
    }
    return p;
}

static void *cb_memcpy(void *dest, const void *src, size_t size, H5FD_file_image_op_t op, void *udata)
{
    (void)op; (void)udata;
    return memcpy(dest, src, size);
}

static void *cb_realloc(void *ptr, size_t size, H5FD_file_image_op_t op, void *udata)
{
    (void)op;
    capture *c = udata;
    void *p = realloc(ptr, size);
    if (p && c) {
        c->last = p;
        c->last_size = size;
    }
    return p;
}

static herr_t cb_free(void *ptr, H5FD_file_image_op_t op, void *udata)
{
    capture *c = udata;
    if (op == H5FD_FILE_IMAGE_OP_FILE_CLOSE && c && !c->buf && ptr && ptr == c->last) {
        c->buf = ptr;
        c->buf_size = c->last_size;
        return 0;
    }
    if (c && ptr == c->last) c->last = NULL;
    free(ptr);
    return 0;
}

static void *cb_udata_copy(void *udata) { return udata; }
static herr_t cb_udata_free(void *udata) { (void)udata; return 0; }

hid_t tb_h5image_fapl(void)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl < 0) return -1;
    if (H5Pset_fapl_core(fapl, (size_t)1 << 20, 0) < 0) {
        H5Pclose(fapl);
        return -1;
    }
    return fapl;
}

void tb_h5image_name(char *out, size_t len)
{
    /* /dev/null is never a folder, so no file of this name can exist: the
     * core driver never finds one to read, or to refuse. (Given the real
     * path, H5Fcreate first opens it tentatively and reads whatever is
     * there, e.g. a stale half-written temporary file.) Unique per call so
     * that two open images never look like one file to HDF5. */
    static unsigned long serial = 0;
    snprintf(out, len, "/dev/null/tumbler-image-%ld-%lu", (long)getpid(), ++serial);
}

hid_t tb_h5image_create(const char *name, hid_t fcpl, hid_t fapl, tb_h5image *img)
{
    (void)name;   /* the file on disk is written by tb_h5image_store only */
    img->cap = calloc(1, sizeof(capture));
    if (!img->cap) return -1;
    H5FD_file_image_callbacks_t cb = {cb_malloc, cb_memcpy, cb_realloc, cb_free,
                                      cb_udata_copy, cb_udata_free, img->cap};
    if (H5Pset_file_image_callbacks(fapl, &cb) < 0) return -1;
    char mem[96];
    tb_h5image_name(mem, sizeof mem);
    return H5Fcreate(mem, H5F_ACC_TRUNC, fcpl, fapl);
}

static int write_all(int fd, const char *buf, size_t len)
{
    while (len > 0) {
        ssize_t got = write(fd, buf, len);
        if (got < 0) {
            if (errno == EINTR) continue;
            return -1;
        }
        buf += got;
        len -= (size_t)got;
    }
    return 0;
}

void tb_h5image_discard(hid_t fid, tb_h5image *img)
{
    if (fid >= 0) H5Fclose(fid);
    capture *c = img->cap;
    if (c) free(c->buf);
    free(c);
    img->cap = NULL;
}

/* The file's true length: the core driver's buffer is its end of
 * allocation rounded up to the growth increment, so take the "end of file
 * address" the superblock records (HDF5 file format, superblock versions 2
 * and 3: signature, version, size of offsets, size of lengths, flags, then
 * base address, extension address, end-of-file address, root address). */
static size_t image_length(const unsigned char *b, size_t buffer)
{
    static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    if (buffer < 48 || memcmp(b, sig, 8) || (b[8] != 2 && b[8] != 3) || b[9] != 8) return buffer;
    uint64_t eof = 0;
    for (int k = 7; k >= 0; k--) eof = (eof << 8) | b[12 + 16 + k];
    return eof > 0 && eof <= buffer ? (size_t)eof : buffer;
}

int tb_h5image_close(hid_t fid, tb_h5image *img, const char *path, const char *what, tb_error *err)
{
    hsize_t size = 0;
    capture *c = img->cap;
    if (H5Fflush(fid, H5F_SCOPE_GLOBAL) < 0 || H5Fget_filesize(fid, &size) < 0 || size == 0 ||
        H5Fclose(fid) < 0 || !c || !c->buf) {
        tb_h5image_discard(-1, img);
        return tb_fail(err, TB_EIO, "cannot write %s %s: HDF5 could not produce the file image",
                       what, path);
    }
    size_t len = size < (hsize_t)c->buf_size ? (size_t)size : c->buf_size;
    c->len = image_length(c->buf, len);
    if (tb_fault_corrupt("image-corrupt") && c->len > 1024)
        memset((char *)c->buf + c->len / 2, 0xff, 256);   /* for the read-back test */
    return TB_OK;
}

const void *tb_h5image_bytes(const tb_h5image *img, size_t *size)
{
    const capture *c = img->cap;
    *size = c && c->buf ? c->len : 0;
    return c ? c->buf : NULL;
}

int tb_h5image_store(const tb_h5image *img, const char *path, const char *what, tb_error *err)
{
    size_t size;
    const char *image = tb_h5image_bytes(img, &size);
    if (!image || size == 0)
        return tb_fail(err, TB_EIO, "cannot write %s %s: no file image", what, path);
    int fd = tb_create_exclusive(path);
    if (fd < 0) return tb_fail(err, TB_EIO, "cannot write %s %s: %s", what, path, strerror(errno));
    /* in two halves, so that the kill tests can stop it half-written
     * (TUMBLER_FAULT=image-write): a partial temporary file, never a
     * partial final one */
    int rc = TB_OK;
    size_t half = size / 2;
    int bad = write_all(fd, image, half);
    if (!bad) tb_fault_point("image-write");
    if (bad || write_all(fd, image + half, size - half) || fsync(fd))
        rc = tb_fail(err, TB_EIO, "cannot write %s %s: %s", what, path, strerror(errno));
    if (close(fd) && !rc)
        rc = tb_fail(err, TB_EIO, "cannot write %s %s: %s", what, path, strerror(errno));
    if (rc) unlink(path);
    return rc;
}

int tb_h5image_write(hid_t fid, tb_h5image *img, const char *path, const char *what, tb_error *err)
{
    int rc = tb_h5image_close(fid, img, path, what, err);
    if (!rc) rc = tb_h5image_store(img, path, what, err);
    tb_h5image_discard(-1, img);
    return rc;
}
