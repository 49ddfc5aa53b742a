/* Running one product of the report as a child process of this same binary
 * (/proc/self/exe), so that a product that fails, or crashes, is a failed
 * section of the page and not the end of the report. The child runs in the
 * report's folder, its stdout and stderr go to files there (logs/), and the
 * `wrote PATH` lines of its stdout say which files it made. */
#include "report.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* At most this much of a child's stdout and stderr is kept (the rest is in
 * the log files). */
#define RP_TEXT_MAX (256 * 1024)

void rp_product_arg(rp_product *p, const char *arg)
{
    if (p->argc < RP_MAX_ARGS) snprintf(p->argv[p->argc++], sizeof p->argv[0], "%s", arg);
}

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    char *buf = malloc(RP_TEXT_MAX + 1);
    size_t n = buf ? fread(buf, 1, RP_TEXT_MAX, f) : 0;
    fclose(f);
    if (buf) buf[n] = 0;
    return buf;
}

/* Files the product wrote, from its `wrote PATH` lines. */
static void collect_files(rp_product *p)
{
    p->nfiles = 0;
    for (const char *s = p->out; s && *s;) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        if (len > 6 && !strncmp(s, "wrote ", 6) && p->nfiles < RP_MAX_FILES && len - 6 < sizeof p->files[0])
            snprintf(p->files[p->nfiles++], sizeof p->files[0], "%.*s", (int)(len - 6), s + 6);
        s = e ? e + 1 : s + len;
    }
}

int rp_product_run(rp_product *p, const char *exe, const char *dir)
{
    char outp[4200], errp[4200];
    snprintf(outp, sizeof outp, "%s/logs/%s.stdout", dir, p->name);
    snprintf(errp, sizeof errp, "%s/logs/%s.stderr", dir, p->name);
    int fo = open(outp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int fe = open(errp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fo < 0 || fe < 0) {
        fprintf(stderr, "tumbler-analyze: report: %s: %s\n", fo < 0 ? outp : errp, strerror(errno));
        if (fo >= 0) close(fo);
        if (fe >= 0) close(fe);
        return -1;
    }
    char *argv[RP_MAX_ARGS + 2];
    argv[0] = (char *)exe;
    for (int i = 0; i < p->argc; i++) argv[i + 1] = p->argv[i];
    argv[p->argc + 1] = NULL;

    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        fprintf(stderr, "tumbler-analyze: report: fork: %s\n", strerror(errno));
        close(fo);
        close(fe);
        return -1;
    }
    if (pid == 0) {
        int in = open("/dev/null", O_RDONLY);
        if (in >= 0) dup2(in, 0);
        dup2(fo, 1);
        dup2(fe, 2);
        if (chdir(dir) != 0) {
            fprintf(stderr, "cannot enter %s: %s\n", dir, strerror(errno));
            _exit(127);
        }
        execv(exe, argv);
        fprintf(stderr, "cannot run %s: %s\n", exe, strerror(errno));
        _exit(127);
    }
    close(fo);
    close(fe);
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
    clock_gettime(CLOCK_MONOTONIC, &t1);
    p->seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    p->ran = 1;
    p->signal = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
    p->status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    free(p->out);
    free(p->err);
    p->out = read_text(outp);
    p->err = read_text(errp);
    collect_files(p);
    return 0;
}

void rp_product_free(rp_product *p)
{
    free(p->out);
    free(p->err);
    p->out = p->err = NULL;
}

int rp_product_ok(const rp_product *p)
{
    return p->ran && p->status == 0 && p->signal == 0;
}

void rp_format(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, n, fmt, ap);
    va_end(ap);
}

int rp_mkdir(const char *path)
{
    char buf[4200];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf) return -1;
    for (char *s = buf + 1; *s; s++) {
        if (*s != '/') continue;
        *s = 0;
        if (mkdir(buf, 0755) != 0 && errno != EEXIST) return -1;
        *s = '/';
    }
    if (mkdir(buf, 0755) != 0 && errno != EEXIST) return -1;
    struct stat st;
    return stat(buf, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : -1;
}
