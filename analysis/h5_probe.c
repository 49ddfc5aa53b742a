/* A damaged file must not crash the analysis, even where the damage is in
 * a part of HDF5's format that has no checksum and the library itself
 * trusts it: libhdf5 1.10.8 (Debian 12) overruns a buffer decoding a
 * virtual dataset's selections from a damaged global heap and aborts
 * (HDF5 issue #2680, fixed upstream after 1.10.8; fuzz/findings/frames/).
 * So before the reader touches a file, a child process (this program run
 * as `tumbler-analyze --h5-probe FILE`) opens every object and reads every
 * attribute of it; if the child dies, the file is refused with a message
 * instead of taking the analysis down. It costs one process and one pass
 * over the file's metadata (milliseconds for a run.h5). */
#include "analyze.h"

#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "h5zstd.h"

static herr_t read_attr(hid_t loc, const char *name, const H5A_info_t *info, void *udata)
{
    (void)info; (void)udata;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0) return 0;
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    hssize_t n = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    size_t size = t >= 0 ? H5Tget_size(t) : 0;
    /* a variable-length string goes through the global heap, as the
     * selections do: read it back in its own type */
    if (t >= 0 && n > 0 && size > 0 && (size_t)n <= ((size_t)1 << 24) / size) {
        void *buf = calloc((size_t)n, size);
        if (buf && H5Aread(a, t, buf) >= 0 && H5Tis_variable_str(t) > 0)
            H5Dvlen_reclaim(t, sp, H5P_DEFAULT, buf);
        free(buf);
    }
    if (sp >= 0) H5Sclose(sp);
    if (t >= 0) H5Tclose(t);
    H5Aclose(a);
    return 0;
}

static herr_t open_object(hid_t root, const char *name, const H5O_info_t *info, void *udata)
{
    (void)udata;
    hid_t o = H5Oopen(root, name, H5P_DEFAULT);   /* a dataset's layout is decoded here */
    if (o < 0) return 0;
    if (info->type == H5O_TYPE_DATASET) {
        hid_t dcpl = H5Dget_create_plist(o);      /* and its virtual mappings here */
        if (dcpl >= 0) H5Pclose(dcpl);
    }
    H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_NATIVE, NULL, read_attr, NULL);
    H5Oclose(o);
    return 0;
}

/* TUMBLER_ANALYZE_PROBE_SECONDS overrides the bound (the fuzz target sets
 * a short one); 30 s otherwise. */
static double probe_seconds(void)
{
    const char *v = getenv("TUMBLER_ANALYZE_PROBE_SECONDS");
    char *end;
    double s = v ? strtod(v, &end) : 0.0;
    return v && end != v && *end == '\0' && s > 0.0 && s < 1e6 ? s : 30.0;
}

int an_h5_probe_main(const char *path)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if (tb_h5zstd_register() < 0) return 1;
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return 1;   /* the reader says why */
    H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_NATIVE, open_object, NULL, H5O_INFO_BASIC);
    H5Fclose(f);
    return 0;
}

int an_h5_probe(const char *path)
{
    /* a fresh process (this program again, `--h5-probe PATH`), not a fork
     * that goes on: a forked copy of a threaded process may deadlock on a
     * lock another thread held. Quiet, glibc's abort message included
     * (which otherwise goes to the terminal): the parent says what
     * happened. */
    extern char **environ;
    size_t n = 0;
    while (environ[n]) n++;
    char **env = malloc((n + 2) * sizeof *env);
    if (!env) return AN_OK;   /* nothing to spare: read it directly, as before */
    memcpy(env, environ, n * sizeof *env);
    env[n] = "LIBC_FATAL_STDERR_=1";
    env[n + 1] = NULL;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    char *argv[] = {"tumbler-analyze", "--h5-probe", (char *)path, NULL};
    pid_t pid;
    int spawned = posix_spawn(&pid, "/proc/self/exe", &fa, NULL, argv, env);
    posix_spawn_file_actions_destroy(&fa);
    free(env);
    if (spawned != 0) return AN_OK;
    /* HDF5 1.10.8 also loops for ever on some damaged global heaps (a
     * fuzzer's find, fuzz/findings/frames/): a file whose metadata takes
     * longer than this is refused too. The metadata pass takes milliseconds
     * on a good file; the bound is generous, and grows with the file. */
    struct stat st;
    double limit = probe_seconds() + (stat(path, &st) == 0 ? (double)st.st_size / 1e7 : 0.0);
    struct timespec nap = {0, 5 * 1000 * 1000}, t0, now;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int status = 0, done = 0;
    for (;;) {
        pid_t got = waitpid(pid, &status, WNOHANG);
        if (got == pid) { done = 1; break; }
        if (got < 0 && errno != EINTR) return AN_OK;
        clock_gettime(CLOCK_MONOTONIC, &now);
        if ((double)(now.tv_sec - t0.tv_sec) + 1e-9 * (double)(now.tv_nsec - t0.tv_nsec) > limit)
            break;
        nanosleep(&nap, NULL);
    }
    if (!done) {
        kill(pid, SIGKILL);
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
        fprintf(stderr, "tumbler-analyze: %s: file: damaged: HDF5 did not finish decoding its "
                "metadata in %.0f s (libhdf5 1.10.8 loops on some damaged global heaps); for a "
                "run's output/run.h5, remove it: `tumbler advance RUNDIR --steps 0` writes it anew "
                "from the segments\n", path, limit);
        return AN_BAD_INPUT;
    }
    if (!WIFSIGNALED(status)) return AN_OK;
    fprintf(stderr, "tumbler-analyze: %s: file: damaged: HDF5 died (%s) decoding its metadata "
            "(a part HDF5 does not checksum, e.g. a virtual dataset's mappings); for a run's "
            "output/run.h5, remove it: `tumbler advance RUNDIR --steps 0` writes it anew from "
            "the segments\n", path, strsignal(WTERMSIG(status)));
    return AN_BAD_INPUT;
}
