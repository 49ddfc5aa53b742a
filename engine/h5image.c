#include "h5image.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fault.h"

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

int tb_h5image_write(hid_t fid, const char *path, const char *what, tb_error *err)
{
    ssize_t size = H5Fget_file_image(fid, NULL, 0);
    char *image = size > 0 ? malloc((size_t)size) : NULL;
    if (!image || H5Fget_file_image(fid, image, (size_t)size) != size) {
        free(image);
        H5Fclose(fid);
        return tb_fail(err, TB_EIO, "cannot write %s %s: HDF5 could not produce the file image",
                       what, path);
    }
    H5Fclose(fid);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    int rc = TB_OK;
    if (fd < 0) {
        rc = tb_fail(err, TB_EIO, "cannot write %s %s: %s", what, path, strerror(errno));
    } else {
        /* in two halves, so that the kill tests can stop it half-written
         * (TUMBLER_FAULT=image-write): a partial temporary file, never a
         * partial final one */
        size_t half = (size_t)size / 2;
        int bad = write_all(fd, image, half);
        if (!bad) tb_fault_point("image-write");
        if (bad || write_all(fd, image + half, (size_t)size - half) || fsync(fd))
            rc = tb_fail(err, TB_EIO, "cannot write %s %s: %s", what, path, strerror(errno));
        if (close(fd) && !rc)
            rc = tb_fail(err, TB_EIO, "cannot write %s %s: %s", what, path, strerror(errno));
        if (rc) unlink(path);
    }
    free(image);
    return rc;
}
