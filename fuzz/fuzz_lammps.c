/* The LAMMPS reader of `tumbler import-lammps` (engine/io/import_lammps.c) on
 * arbitrary bytes: each input is a data file or a dump, read by
 * tb_lammps_read as the command reads it (the last snapshot of a dump). An
 * accepted file is checked for what tb_lammps_read promises. */
#include <math.h>
#include <string.h>

#include "fuzz_common.h"
#include "import_lammps.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_quiet_stderr();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0) return 0;
    tb_lammps l;
    tb_error err;
    if (tb_lammps_read(path, -1, &l, &err) == TB_OK) {
        /* import_lammps.h: n >= 1, ids increasing from >= 1, types >= 1,
         * finite positive diameters, finite positions, velocities, spins */
        if (l.n < 1) abort();
        for (int64_t k = 0; k < l.n; k++) {
            const tb_lammps_atom *a = &l.a[k];
            if (a->id < 1 || (k > 0 && a->id <= l.a[k - 1].id) || a->type < 1) abort();
            if (!(a->d > 0) || !isfinite(a->d)) abort();
            for (int j = 0; j < 3; j++)
                if (!isfinite(a->x[j]) || !isfinite(a->v[j]) || !isfinite(a->w[j])) abort();
        }
        tb_lammps_free(&l);
    } else {
        fuzz_say("fuzz_lammps", err.msg);
    }
    close(fd);
    return 0;
}
