/* For the targets whose reader goes through HDF5 (checkpoint, frames).
 *
 * HDF5 1.10.8 (Debian 12) leaks the partly decoded object header when a
 * corrupted one fails its checksum (the error path of H5C_protect): a leak
 * inside the library, on exactly the inputs fuzzing makes. libhdf5 has no
 * frame pointers, so such a leak's stack ends in libhdf5 and only the
 * module name matches; that suppression would also hide an HDF5 object that
 * our reader forgets to close, so fuzz_h5_check_closed() checks that after
 * every input instead: no file, dataset, group, type, space or attribute of
 * the input may stay open. */
#ifndef TB_FUZZ_HDF5_H
#define TB_FUZZ_HDF5_H

#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>

const char *__lsan_default_suppressions(void) __attribute__((used));
const char *__lsan_default_suppressions(void)
{
    return "leak:H5C_protect\nleak:libhdf5_serial.so\nleak:libhdf5.so\n";
}

/* HDF5 quiet, and without its free lists (which recycle blocks and so
 * would hide a use after free from ASan). */
static inline void fuzz_h5_init(void)
{
    H5set_free_list_limits(0, 0, 0, 0, 0, 0);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/* Every HDF5 identifier the reader opened is closed again. */
static inline void fuzz_h5_check_closed(const char *target)
{
    ssize_t open_files = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
    if (open_files != 0) {
        fprintf(fuzz_real_stderr ? fuzz_real_stderr : stderr,
                "%s: %zd HDF5 objects left open after the input\n", target, open_files);
        abort();
    }
}

#endif
