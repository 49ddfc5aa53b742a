/* The analysis reader (analysis/frames.c) on arbitrary bytes: each input is
 * an output file (run.h5, a segment or any H5MD file), written to a
 * temporary file (fuzz_common.h) and opened by an_run_open as
 * tumbler-analyze opens it; then its first and last frames and profiles are
 * read as the products read them. */
#include <stdlib.h>
#include <string.h>

#include "analyze.h"
#include "fuzz_common.h"
#include "fuzz_hdf5.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    /* the reader's probe runs this program again as `--h5-probe FILE`
     * (analysis/h5_probe.c); libFuzzer calls this before it reads flags */
    if (*argc == 3 && !strcmp((*argv)[1], "--h5-probe")) exit(an_h5_probe_main((*argv)[2]));
    /* an input on which HDF5 loops is refused after 2 s, under libFuzzer's -timeout */
    setenv("TUMBLER_ANALYZE_PROBE_SECONDS", "2", 0);
    fuzz_h5_init();
    fuzz_quiet_stderr();
    return 0;
}

static void read_samples(const an_run *r)
{
    long long want[2] = {0, 0};
    if (r->nframes > 0 && r->nparticles > 0) {
        float *pos = malloc(sizeof *pos * 3 * (size_t)r->nparticles);
        want[1] = r->nframes - 1;
        for (int k = 0; pos && k < 2; k++) an_run_frame(r, want[k], pos);
        free(pos);
    }
    if (r->nprofiles > 0 && r->nslices > 0) {
        double *vol = malloc(sizeof *vol * (size_t)r->nspecies * (size_t)r->nslices);
        want[1] = r->nprofiles - 1;
        for (int k = 0; vol && k < 2; k++) an_run_profile(r, want[k], vol);
        free(vol);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[320];
    if (fuzz_tmpfile_write(data, size, "input.h5", path) < 0) return 0;
    an_run r;
    if (an_run_open(&r, path) == AN_OK) {
        read_samples(&r);
        an_run_close(&r);
    }
    fuzz_h5_check_closed("fuzz_frames");
    return 0;
}
