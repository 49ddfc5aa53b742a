/* What every fuzz target shares: the input handed to a reader that takes a
 * path, so that the reader runs exactly as the CLI runs it: as an anonymous
 * in-memory file (memfd, named /proc/self/fd/N) for the stdio readers, or
 * as a file in a private temporary folder for HDF5 (which resolves the path
 * with realpath, and a memfd's link names no file); and a quiet C stderr (the readers print a message per bad input:
 * millions of lines). The sanitizers write their reports to fd 2 directly,
 * so those are never silenced. */
#ifndef TB_FUZZ_COMMON_H
#define TB_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

/* An in-memory file holding data; its path in path. Returns the fd (close
 * it when done) or -1. */
static inline int fuzz_memfile(const uint8_t *data, size_t size, char path[64])
{
    int fd = memfd_create("fuzz-input", MFD_CLOEXEC);
    if (fd < 0) return -1;
    size_t done = 0;
    while (done < size) {
        ssize_t w = write(fd, data + done, size - done);
        if (w <= 0) {
            close(fd);
            return -1;
        }
        done += (size_t)w;
    }
    snprintf(path, 64, "/proc/self/fd/%d", fd);
    return fd;
}

/* A file FOLDER/NAME in a temporary folder of this process (under TMPDIR or
 * /tmp, removed at exit), rewritten with each input: its path in path. */
static char fuzz_tmpdir[256], fuzz_tmpfile[320];

static void fuzz_tmp_cleanup(void)
{
    if (fuzz_tmpfile[0]) unlink(fuzz_tmpfile);
    if (fuzz_tmpdir[0]) rmdir(fuzz_tmpdir);
}

static inline int fuzz_tmpfile_write(const uint8_t *data, size_t size, const char *name, char path[320])
{
    if (!fuzz_tmpdir[0]) {
        const char *tmp = getenv("TMPDIR");
        snprintf(fuzz_tmpdir, sizeof fuzz_tmpdir, "%s/tumbler-fuzz-XXXXXX", tmp && *tmp ? tmp : "/tmp");
        if (!mkdtemp(fuzz_tmpdir)) {
            perror("fuzz: mkdtemp");
            abort();
        }
        snprintf(fuzz_tmpfile, sizeof fuzz_tmpfile, "%s/%s", fuzz_tmpdir, name);
        atexit(fuzz_tmp_cleanup);
    }
    FILE *f = fopen(fuzz_tmpfile, "wb");
    if (!f) return -1;
    size_t w = fwrite(data, 1, size, f);
    if (fclose(f) != 0 || w != size) return -1;
    snprintf(path, 320, "%s", fuzz_tmpfile);
    return 0;
}

/* C stdio's stderr pointed at /dev/null (glibc lets stderr be assigned),
 * unless TB_FUZZ_VERBOSE is set: then the readers' messages are seen, and
 * fuzz_say prints why each input was refused. */
static FILE *fuzz_real_stderr;

static inline void fuzz_say(const char *target, const char *why)
{
    if (getenv("TB_FUZZ_VERBOSE")) fprintf(stderr, "%s: refused: %s\n", target, why);
}

static inline void fuzz_quiet_stderr(void)
{
    if (getenv("TB_FUZZ_VERBOSE")) return;
    FILE *null = fopen("/dev/null", "w");
    if (!null) return;
    fuzz_real_stderr = stderr;
    stderr = null;
}

#endif
