/* tumbler: the command line. init builds a run from a scene, advance moves
 * it on from its newest checkpoint, info and export read it. */
#define _XOPEN_SOURCE 700   /* nftw */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <time.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <dirent.h>
#include <ftw.h>
#include <unistd.h>

#include <hdf5.h>
#include <sundials/sundials_version.h>
#include <xxhash.h>
#include <zstd.h>

#include "advance.h"
#include "checkpoint.h"
#include "energy.h"
#include "export.h"
#include "fault.h"
#include "fill.h"
#include "h5util.h"
#include "json.h"
#include "import_lammps.h"
#include "output.h"
#include "records.h"
#include "scene.h"
#include "stability.h"
#include "state_hash.h"
#include "verlet.h"
#include "tb_build_info.h"   /* generated: cmake/build_info.cmake */

/* Exit statuses (docs/cli.md). */
enum {
    EXIT_USAGE = 1,
    EXIT_INPUT = 2,     /* bad scene, CSV or checkpoint */
    EXIT_IO = 3,        /* a file could not be written or read */
    EXIT_BLOWUP = 4,    /* numerical blow-up: state not written */
    EXIT_STOPPED = 5,   /* stopped early (signal, --max-wall), checkpoint written: nothing lost */
    EXIT_BUSY = 75      /* another invocation holds the run (EX_TEMPFAIL) */
};

static int exit_code(int rc)
{
    switch (rc) {
    case TB_OK: return 0;
    case TB_EINVAL: return EXIT_INPUT;
    case TB_EBLOWUP: return EXIT_BLOWUP;
    case TB_EBUSY: return EXIT_BUSY;
    default: return EXIT_IO;
    }
}

static int report(int rc, const tb_error *err)
{
    if (rc) fprintf(stderr, "tumbler: %s\n", err->msg);
    return exit_code(rc);
}

static const char *usage_main =
    "usage: tumbler COMMAND [options]\n"
    "  init SCENE RUNDIR       create RUNDIR with the scene and its step-0 checkpoint\n"
    "  advance RUNDIR ...      advance the run from its newest checkpoint\n"
    "  info [--json] RUNDIR    print the newest checkpoint's state and state hash\n"
    "  export RUNDIR ...       write the newest checkpoint, or a recorded frame (--at REV),\n"
    "                          as a fill CSV, extended XYZ, LAMMPS data file or dump\n"
    "  import-lammps FILE ...  a LAMMPS data file or dump as a scene's [fill] particles CSV\n"
    "--version: the version, the git commit it was built from, the libraries.\n"
    "Each command takes --help. Exit status: 0 success, 1 usage, 2 bad input,\n"
    "3 I/O error, 4 numerical blow-up, 5 stopped early (nothing lost), 75 run busy.\n";

static const char *usage_init =
    "usage: tumbler init [--force] SCENE RUNDIR\n"
    "Validates SCENE, builds the initial state, creates RUNDIR (which must not\n"
    "exist or be empty) holding scene.ini (a copy of SCENE) and\n"
    "checkpoints/ckpt-000000000000.h5. Prints N per species, the time-step\n"
    "limits (collision time, Verlet stability bounds, accuracy bound) and dt as\n"
    "a fraction of each. Nothing is written if the scene is refused.\n"
    "  --force   accept a dt beyond the stability bound of one contact (which\n"
    "            is otherwise refused): the run will most likely blow up\n";

static const char *usage_advance =
    "usage: tumbler advance RUNDIR (--to-rev K | --revs N | --to-step S | --steps N)\n"
    "                       [--threads T] [--fixed-threads] [--max-wall S]\n"
    "                       [--checkpoint-every S] [--rebuild-output] [--progress S]\n"
    "                       [--json]\n"
    "Advances from the newest checkpoint and writes the next one.\n"
    "  --to-rev K    to the end of revolution K (absolute): step ceil(K T / dt)\n"
    "  --revs N      to the end of revolution (completed revolutions + N)\n"
    "  --to-step S   to step S (absolute)\n"
    "  --steps N     N more steps\n"
    "  --threads T   at most T OpenMP threads (results are identical for any T);\n"
    "                fewer while that is faster, e.g. beside another process that\n"
    "                holds a core (measured over quarter-second windows)\n"
    "  --fixed-threads  always T threads (benchmarks)\n"
    "  --max-wall S  stop early so that the run has ended, checkpointed, within S\n"
    "                seconds of wall time (exit status 5)\n"
    "  --checkpoint-every S  also checkpoint every S seconds of wall time\n"
    "                (default 1800; 0: only at the end)\n"
    "  --rebuild-output  continue although output segments the checkpoint records\n"
    "                are missing or changed: re-derive the records from the segment\n"
    "                files present, warn about every gap (docs/output.md)\n"
    "  --progress S  a progress line every S seconds of wall time (default: 0.5,\n"
    "                in place, on a terminal; 60 otherwise; 0: after every step)\n"
    "  --json        also print the closing record, one JSON object, as the last\n"
    "                line of stdout, whatever the outcome (docs/json.md)\n"
    "SIGTERM, SIGINT and SIGUSR1 finish the current step, checkpoint it and exit\n"
    "with status 5: re-issuing the same absolute request then ends exactly where an\n"
    "uninterrupted run would.\n"
    "Reads RUNDIR/scene.ini: its target and recording may change during a run,\n"
    "its physics may not. Ends with one line: wall time, particle-steps/s,\n"
    "largest overlap, energy-balance residual.\n";

static const char *usage_info =
    "usage: tumbler info [--json] RUNDIR\n"
    "Prints step, time, revolutions done, N per species, dt, the energies and\n"
    "state-hash: a hash of everything that decides the run's future.\n"
    "  --json   the same and the scene's values as one JSON object (docs/json.md)\n";

static const tb_build_id build_id = {TB_BUILD_VERSION, TB_BUILD_COMMIT};

/* --version: this build and the libraries it runs with (their own
 * versions, as loaded) */
static int print_version(void)
{
    unsigned maj, min, rel;
    H5get_libversion(&maj, &min, &rel);
    char sundials[32] = "?";
    SUNDIALSGetVersion(sundials, (int)sizeof sundials);
    unsigned xxh = XXH_versionNumber();
    printf("tumbler %s (git %s)\n", build_id.version, build_id.commit);
    printf("HDF5 %u.%u.%u, zstd %s, SUNDIALS %s, xxHash %u.%u.%u, OpenMP %d\n", maj, min, rel,
           ZSTD_versionString(), sundials, xxh / 10000, xxh / 100 % 100, xxh % 100, _OPENMP);
    return 0;
}

static int wants_help(int argc, char **argv)
{
    for (int a = 0; a < argc; a++)
        if (!strcmp(argv[a], "--help") || !strcmp(argv[a], "-h")) return 1;
    return 0;
}

static int parse_int64(const char *text, int64_t *out)
{
    char *end;
    errno = 0;
    long long v = strtoll(text, &end, 10);
    if (errno || end == text || *end || v < 0) return 0;
    *out = v;
    return 1;
}

/* `to` is created exclusively (h5util.h): never through a planted symlink */
static int copy_file(const char *from, const char *to, tb_error *err)
{
    FILE *in = fopen(from, "rb");
    if (!in) return tb_fail(err, TB_EIO, "%s: cannot read: %s", from, strerror(errno));
    int fd = tb_create_exclusive(to);
    FILE *out = fd >= 0 ? fdopen(fd, "wb") : NULL;
    if (!out) {
        int e = errno;
        if (fd >= 0) close(fd);
        fclose(in);
        return tb_fail(err, TB_EIO, "%s: cannot write: %s", to, strerror(e));
    }
    char buf[65536];
    size_t got;
    int ok = 1;
    while ((got = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, got, out) != got) ok = 0;
    if (ferror(in)) ok = 0;
    if (fflush(out) || fsync(fileno(out))) ok = 0;
    fclose(in);
    if (fclose(out)) ok = 0;
    if (!ok) return tb_fail(err, TB_EIO, "%s: write failed: %s", to, strerror(errno));
    return TB_OK;
}

/* Removes a tree without following symlinks (nftw FTW_PHYS). */
static int remove_entry(const char *path, const struct stat *st, int type, struct FTW *ftw)
{
    (void)st; (void)ftw;
    return type == FTW_DP ? rmdir(path) : unlink(path);
}

static int remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) return errno == ENOENT ? 0 : -1;
    return nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* The folder a path lives in ("." for a bare name), into out. */
static void parent_dir(const char *path, char *out, size_t len)
{
    snprintf(out, len, "%s", path);
    size_t n = strlen(out);
    while (n > 1 && out[n - 1] == '/') out[--n] = '\0';
    char *slash = strrchr(out, '/');
    if (!slash) snprintf(out, len, ".");
    else if (slash == out) out[1] = '\0';
    else *slash = '\0';
}

/* RUNDIR may not exist, or be an empty folder. */
static int check_new_rundir(const char *rundir, tb_error *err)
{
    DIR *d = opendir(rundir);
    if (!d) {
        if (errno == ENOENT) return TB_OK;
        return tb_fail(err, TB_EIO, "%s: cannot use as a run folder: %s", rundir, strerror(errno));
    }
    struct dirent *e;
    int empty = 1;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) empty = 0;
    closedir(d);
    if (!empty)
        return tb_fail(err, TB_EINVAL, "%s: exists and is not empty; refusing to overwrite a run",
                       rundir);
    return TB_OK;
}

static void print_species_counts(const tb_sim *s, FILE *out)
{
    int64_t count[TB_MAX_SPECIES] = {0};
    for (int64_t p = 0; p < s->n; p++) count[s->species[p]]++;
    fprintf(out, "N: %lld", (long long)s->n);
    for (int c = 0; c < s->scene.nspecies; c++)
        fprintf(out, "  %s %lld", s->scene.species[c].name, (long long)count[c]);
    fputc('\n', out);
}

/* The time-step limits of the particles really there (a CSV may hold
 * smaller ones than the scene's species ranges), and dt as a fraction of
 * each. */
static void print_limits(const tb_stability *st, double dt, int dt_auto, FILE *out)
{
    fprintf(out, "collision time t_c: %.6g (%s), %.6g (lightest particle on a wall)%s\n",
            st->t_c, st->pairs ? "lightest pair" : "one particle: the wall's", st->t_c_wall,
            st->overdamped ? "; overdamped: the contact does not oscillate, t_c is pi sqrt(m_eff/k_n)" : "");
    fprintf(out, "stability bound, one contact: %.6g (%s mode, %s)\n", st->bound,
            st->one.transverse ? "transverse" : "normal", st->one.what);
    char transverse[128] = "no transverse mode (no friction)";
    if (isfinite(st->transverse.bound_z))
        snprintf(transverse, sizeof transverse, "transverse mode %.6g, %s", st->transverse.bound_z,
                 st->transverse.what);
    fprintf(out, "stability bound, %g contacts: %.6g (normal mode %.6g, %s; %s); safety factor "
            "%.3g\n", TB_STABILITY_COORDINATION, st->bound_z, st->normal.bound_z, st->normal.what,
            transverse, st->safety);
    fprintf(out, "accuracy bound t_c/%g: %.6g\n", TB_ACCURACY_TC_FRACTION, st->accuracy);
    fprintf(out, "dt: %.6g%s = t_c / %.1f, %.3g of the one-contact bound, %.3g of the %g-contact "
            "bound, %.3g of the accuracy bound\n", dt, dt_auto ? " (auto)" : "", st->t_c / dt,
            dt / st->bound, dt / st->bound_z, TB_STABILITY_COORDINATION, dt / st->accuracy);
}

/* dt beyond the one-contact stability bound is refused (unless force):
 * a single pair would diverge. Beyond the multi-contact or the accuracy
 * bound, a warning. */
static int check_dt(const tb_scene *sc, const tb_stability *st, double dt, int force, tb_error *err)
{
    const char *hint = sc->dt_auto && sc->particles_csv[0]
        ? " (dt = auto follows the [species] diameters and spreads; the particles file holds "
          "smaller particles)" : "";
    if (dt > st->bound) {
        if (!force)
            return tb_fail(err, TB_EINVAL, "%s: [run] dt = %.6g is beyond the Verlet stability bound "
                           "%.6g of one contact (%s mode, %s)%s; use dt <= %.6g (dt = auto gives %.6g), "
                           "or init --force to run it anyway", sc->path, dt, st->bound,
                           st->one.transverse ? "transverse" : "normal", st->one.what, hint,
                           st->bound_z, tb_scene_auto_dt(sc));
        fprintf(stderr, "tumbler: warning: %s: [run] dt = %.6g is beyond the stability bound %.6g "
                "(--force): expect a numerical blow-up\n", sc->path, dt, st->bound);
    } else if (dt > st->bound_z) {
        fprintf(stderr, "tumbler: warning: %s: [run] dt = %.6g is beyond the stability bound %.6g "
                "of a particle held by %g contacts%s\n", sc->path, dt, st->bound_z,
                TB_STABILITY_COORDINATION, hint);
    }
    if (dt > st->accuracy)
        fprintf(stderr, "tumbler: warning: %s: [run] dt = %.6g is beyond the accuracy bound "
                "t_c/%g = %.6g (docs/accuracy.md)\n", sc->path, dt, TB_ACCURACY_TC_FRACTION,
                st->accuracy);
    return TB_OK;
}

static void particle_limits(const tb_sim *s, tb_stability *st)
{
    double dmin[TB_MAX_SPECIES] = {0};
    for (int64_t p = 0; p < s->n; p++) {
        int c = s->species[p];
        if (dmin[c] <= 0.0 || s->diameter[p] < dmin[c]) dmin[c] = s->diameter[p];
    }
    tb_stability_compute(&s->scene, dmin, s->n >= 2, st);
}

/* The run folder is built aside, in RUNDIR.init-tmp (a stale one, left by
 * a killed init, is removed first), and renamed into place: RUNDIR either
 * does not exist (or is the empty folder it was) or is complete, so a
 * killed init re-issued succeeds. ck gets the checkpoint's final path. */
static int build_rundir(const tb_sim *s, const char *scene_path, const char *rundir, char *ck,
                        size_t cklen, tb_error *err)
{
    char tmp[TB_PATH_MAX + 16], dst[TB_PATH_MAX + 48], parent[TB_PATH_MAX + 16];
    size_t rl = strlen(rundir);
    while (rl > 1 && rundir[rl - 1] == '/') rl--;   /* "run/" is the folder "run" */
    int w = snprintf(tmp, sizeof tmp, "%.*s.init-tmp", (int)rl, rundir);
    if (w < 0 || (size_t)w >= sizeof tmp)
        return tb_fail(err, TB_EINVAL, "%s: run folder path too long", rundir);
    if (remove_tree(tmp) != 0)
        return tb_fail(err, TB_EIO, "%s: cannot remove the leftover of an interrupted init: %s", tmp,
                       strerror(errno));
    if (mkdir(tmp, 0777) != 0)
        return tb_fail(err, TB_EIO, "%s: cannot create: %s", tmp, strerror(errno));
    snprintf(dst, sizeof dst, "%s/scene.ini", tmp);
    int rc = copy_file(scene_path, dst, err);
    if (!rc) tb_fault_point("init-scene");
    char built[TB_PATH_MAX + 64];
    if (!rc) rc = tb_checkpoint_write(s, tmp, built, sizeof built, err);
    if (!rc && tb_fsync_path(tmp, O_RDONLY | O_DIRECTORY) != 0)
        rc = tb_fail(err, TB_EIO, "%s: cannot sync: %s", tmp, strerror(errno));
    if (!rc) tb_fault_point("init-rename");
    /* rename replaces RUNDIR only if it is an empty folder (or absent) */
    if (!rc && rename(tmp, rundir) != 0)
        rc = tb_fail(err, errno == ENOTEMPTY || errno == EEXIST ? TB_EINVAL : TB_EIO,
                     "%s: cannot move the new run into place (from %s): %s", rundir, tmp,
                     strerror(errno));
    if (rc) {
        remove_tree(tmp);
        return rc;
    }
    parent_dir(rundir, parent, sizeof parent);
    if (tb_fsync_path(parent, O_RDONLY | O_DIRECTORY) != 0)
        return tb_fail(err, TB_EIO, "%s: created, but its folder %s not synced: %s", rundir, parent,
                       strerror(errno));
    const char *base = strrchr(built, '/');
    int wc = snprintf(ck, cklen, "%.*s/checkpoints/%s", (int)rl, rundir, base ? base + 1 : built);
    if (wc < 0 || (size_t)wc >= cklen) ck[0] = '\0';   /* only printed */
    return TB_OK;
}

static int cmd_init(int argc, char **argv)
{
    if (wants_help(argc, argv)) { fputs(usage_init, stdout); return 0; }
    int force = argc > 0 && !strcmp(argv[0], "--force");
    if (force) { argc--; argv++; }
    if (argc != 2) { fputs(usage_init, stderr); return EXIT_USAGE; }
    const char *scene_path = argv[0], *rundir = argv[1];
    tb_error err = {{0}};
    tb_scene sc;
    tb_sim s;
    int rc = tb_scene_load(scene_path, &sc, &err);
    if (!rc) rc = check_new_rundir(rundir, &err);
    if (rc) return report(rc, &err);
    rc = tb_fill(&s, &sc, &err);
    if (rc) return report(rc, &err);
    tb_stability st;
    particle_limits(&s, &st);
    rc = check_dt(&sc, &st, s.dt, force, &err);
    if (rc) { tb_sim_free(&s); return report(rc, &err); }
    rc = tb_verlet_prepare(&s, &err);
    if (!rc) tb_verlet_initial_forces(&s);
    char ck[TB_PATH_MAX + 64];
    if (!rc) rc = build_rundir(&s, scene_path, rundir, ck, sizeof ck, &err);
    if (!rc) {
        print_species_counts(&s, stdout);
        print_limits(&st, s.dt, sc.dt_auto, stdout);
        if (s.grow_steps > 0)
            printf("settling: diameters grow from %.3f of their size to full size over "
                   "steps 0..%lld, so the lattice start has no overlaps\n",
                   s.grow_scale0, (long long)s.grow_steps);
        if (sc.omega > 0.0)
            printf("revolution: %.6g time units = %lld steps; target %lld revolutions\n",
                   2.0 * M_PI / sc.omega, (long long)tb_sim_rev_end_step(&s, 1),
                   (long long)sc.revolutions);
        printf("wrote %s\n", ck);
    }
    tb_sim_free(&s);
    return report(rc, &err);
}

/* Loads RUNDIR/scene.ini and the newest good checkpoint. */
static int open_run(const char *rundir, tb_scene *sc, tb_sim *s, char *ck, size_t cklen,
                    tb_error *err)
{
    char path[TB_PATH_MAX + 32];
    memset(s, 0, sizeof *s);   /* tb_sim_free(s) is safe on every path */
    snprintf(path, sizeof path, "%s/scene.ini", rundir);
    int rc = tb_scene_load(path, sc, err);
    if (rc) return rc;
    rc = tb_checkpoint_read_latest(s, rundir, sc, ck, cklen, err);
    if (!rc && sc->dt_auto && s->dt != sc->dt)
        fprintf(stderr, "tumbler: note: %s: dt = auto was resolved to %.17g when this run started; "
                        "this build's rule gives %.17g; the run keeps its own\n", path, s->dt, sc->dt);
    if (!rc) sc->dt = s->dt;
    return rc;
}

/* Refuses to start hours of work that could not be saved: the next
 * checkpoint needs about as much room as the newest one, and the temporary
 * file exists beside the old ones until the rename, so ask for twice its
 * size plus a reserve. */
static int check_free_space(const char *rundir, const char *newest, tb_error *err)
{
    struct stat st;
    struct statvfs vfs;
    if (stat(newest, &st) || statvfs(rundir, &vfs)) return TB_OK;  /* cannot tell: try */
    unsigned long long need = 2ull * (unsigned long long)st.st_size + (1ull << 20);
    unsigned long long avail = (unsigned long long)vfs.f_bavail * vfs.f_frsize;
    if (avail < need)
        return tb_fail(err, TB_EIO, "%s: not enough free space to checkpoint: %llu bytes "
                       "free, %llu needed (twice the newest checkpoint %s, plus 1 MiB)",
                       rundir, avail, need, newest);
    return TB_OK;
}

/* Two locks, both released by the kernel when this process ends:
 * - flock on RUNDIR/lock, the lock other tools (tumbler-chain, flock(1))
 *   know; after locking, the file must still be the one at RUNDIR/lock
 *   (same st_dev, st_ino), else it was removed or replaced meanwhile and we
 *   try again;
 * - flock on the run folder itself, which nobody can delete while the run
 *   is there: removing RUNDIR/lock never lets a second advance in. */
static int lock_run(const char *rundir, int *fd_out, int *dirfd_out, tb_error *err)
{
    char path[TB_PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/lock", rundir);
    int dfd = open(rundir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0)
        return tb_fail(err, TB_EIO, "%s: cannot open the run folder: %s", rundir, strerror(errno));
    if (flock(dfd, LOCK_EX | LOCK_NB)) {
        int e = errno;
        close(dfd);
        if (e == EWOULDBLOCK)
            return tb_fail(err, TB_EBUSY, "%s: busy: another invocation is advancing this run", rundir);
        /* NFS emulates flock with fcntl locks, which a folder opened
         * read-only cannot take (EBADF): there, the lock file alone */
        dfd = -1;
    }
    for (int attempt = 0; attempt < 100; attempt++) {
        int fd = open(path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd < 0) {
            int e = errno;
            if (dfd >= 0) close(dfd);
            return tb_fail(err, TB_EIO, "%s: cannot open the lock file: %s", path, strerror(e));
        }
        if (flock(fd, LOCK_EX | LOCK_NB)) {
            int e = errno;
            close(fd);
            if (dfd >= 0) close(dfd);
            if (e == EWOULDBLOCK)
                return tb_fail(err, TB_EBUSY, "%s: busy: another invocation holds %s", rundir, path);
            return tb_fail(err, TB_EIO, "%s: cannot lock: %s", path, strerror(e));
        }
        struct stat held, now;
        if (fstat(fd, &held) == 0 && lstat(path, &now) == 0 && held.st_dev == now.st_dev &&
            held.st_ino == now.st_ino) {
            *fd_out = fd;
            *dirfd_out = dfd;
            return TB_OK;
        }
        close(fd);   /* removed or replaced after we opened it: again */
    }
    if (dfd >= 0) close(dfd);
    return tb_fail(err, TB_EIO, "%s: the lock file keeps being replaced", path);
}

static volatile sig_atomic_t stop_requested = 0;

static void on_stop_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void install_stop_handlers(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGUSR1, &sa, NULL);
}

static int parse_seconds(const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end || !(v >= 0.0) || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

typedef struct checkpoint_ctx {
    const char *rundir;
    char *path;
    size_t len;
    tb_output *out;
    double write_seconds;   /* spent writing segments, checkpoints, run.h5 */
    int writes;
    char written[TB_PATH_MAX + 64];   /* the last checkpoint written ("" none) */
} checkpoint_ctx;

static double monotonic_seconds(void);

/* Segment, checkpoint, run.h5 (output.h), timed for the closing line. */
static int write_checkpoint(checkpoint_ctx *c, tb_sim *s, tb_error *err)
{
    double t0 = monotonic_seconds();
    int rc = tb_output_checkpoint(c->out, s, c->path, c->len, err);
    c->write_seconds += monotonic_seconds() - t0;
    c->writes++;
    if (!rc) snprintf(c->written, sizeof c->written, "%s", c->path);
    return rc;
}

static int write_intermediate(tb_sim *s, void *ctx, tb_error *err)
{
    checkpoint_ctx *c = ctx;
    int rc = write_checkpoint(c, s, err);
    if (!rc) {
        printf("wrote %s (intermediate)\n", c->path);
        fflush(stdout);
    }
    return rc;
}

/* Progress: refreshed in place on a terminal, a plain line a minute
 * otherwise (a batch log). */
static void print_progress(const tb_sim *s, double elapsed, int64_t step0, int64_t to_step, void *ctx)
{
    int tty = *(const int *)ctx;
    double frac = to_step > step0 ? (double)(s->step - step0) / (double)(to_step - step0) : 1.0;
    double rate = elapsed > 0.0 ? (double)(s->step - step0) / elapsed : 0.0;   /* steps/s */
    double eta = rate > 0.0 ? (double)(to_step - s->step) / rate : 0.0;
    char revs[96] = "";
    if (s->scene.omega > 0.0) {
        /* where the run is and where this request ends (not the scene's
         * target: advance --revs 1 from revolution 6 ends at 7) */
        double steps_per_rev = 2.0 * M_PI / s->scene.omega / s->dt;
        int64_t k = tb_sim_revs_done_at(s, to_step);
        char of[32];
        if (tb_sim_rev_end_step(s, k) == to_step) snprintf(of, sizeof of, "%lld", (long long)k);
        else snprintf(of, sizeof of, "%.2f", (double)to_step / steps_per_rev);   /* mid-revolution */
        snprintf(revs, sizeof revs, "rev %.2f of %s, %.3g rev/h, ", (double)s->step / steps_per_rev,
                 of, rate * 3600.0 / steps_per_rev);
    }
    fprintf(stdout, "%sprogress: step %lld of %lld (%.1f%%), %s%.3g particle-steps/s, ETA %.0f s%s",
            tty ? "\r" : "", (long long)s->step, (long long)to_step, 100.0 * frac, revs,
            rate * (double)s->n, eta, tty ? "\033[K" : "\n");
    fflush(stdout);
}

static double monotonic_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The closing record of advance --json (records.h), printed once on every
 * way out after the options are read. */
static int advance_end(const tb_advance_record *rec, int json, int status)
{
    if (json) {
        tb_advance_record r = *rec;
        r.exit_status = status;
        tb_record_advance(stdout, &build_id, &r);
    }
    return status;
}

static int cmd_advance(int argc, char **argv)
{
    /* first, so that a signal never finds the default action (death) */
    install_stop_handlers();
    if (wants_help(argc, argv)) { fputs(usage_advance, stdout); return 0; }
    if (argc < 1) { fputs(usage_advance, stderr); return EXIT_USAGE; }
    const char *rundir = argv[0];
    enum { NONE, TO_REV, REVS, TO_STEP, STEPS } mode = NONE;
    static const char *const mode_option[] = {"", "--to-rev", "--revs", "--to-step", "--steps"};
    int64_t value = 0, threads = 0;
    int rebuild_output = 0, json = 0, fixed_threads = 0;
    double max_wall = 0.0, checkpoint_every = 1800.0, progress_every = -1.0;
    for (int a = 1; a < argc; a++) {
        const char *opt = argv[a];
        if (!strcmp(opt, "--max-wall") || !strcmp(opt, "--checkpoint-every") ||
            !strcmp(opt, "--progress")) {
            double v;
            if (a + 1 >= argc || !parse_seconds(argv[a + 1], &v)) {
                fprintf(stderr, "tumbler advance: %s needs a number of seconds >= 0\n", opt);
                return EXIT_USAGE;
            }
            *(!strcmp(opt, "--max-wall") ? &max_wall
              : !strcmp(opt, "--progress") ? &progress_every : &checkpoint_every) = v;
            a++;
            continue;
        }
        if (!strcmp(opt, "--rebuild-output")) {
            rebuild_output = 1;
            continue;
        }
        if (!strcmp(opt, "--json")) {
            json = 1;
            continue;
        }
        if (!strcmp(opt, "--fixed-threads")) {
            fixed_threads = 1;
            continue;
        }
        int is_target = !strcmp(opt, "--to-rev") || !strcmp(opt, "--revs") ||
                        !strcmp(opt, "--to-step") || !strcmp(opt, "--steps");
        if (!is_target && strcmp(opt, "--threads")) {
            fprintf(stderr, "tumbler advance: unknown option %s\n", opt);
            return EXIT_USAGE;
        }
        int64_t v;
        if (a + 1 >= argc || !parse_int64(argv[a + 1], &v)) {
            fprintf(stderr, "tumbler advance: %s needs a non-negative integer\n", opt);
            return EXIT_USAGE;
        }
        a++;
        if (!strcmp(opt, "--threads")) {
            if (v < 1) { fprintf(stderr, "tumbler advance: --threads must be >= 1\n"); return EXIT_USAGE; }
            threads = v;
            continue;
        }
        if (mode != NONE) {
            fprintf(stderr, "tumbler advance: give one of --to-rev, --revs, --to-step, --steps\n");
            return EXIT_USAGE;
        }
        mode = !strcmp(opt, "--to-rev") ? TO_REV : !strcmp(opt, "--revs") ? REVS
             : !strcmp(opt, "--to-step") ? TO_STEP : STEPS;
        value = v;
    }
    if (mode == NONE) { fputs(usage_advance, stderr); return EXIT_USAGE; }
    if (threads > 0) omp_set_num_threads((int)threads);

    double t_start = monotonic_seconds();
    tb_error err = {{0}};
    tb_advance_record rec = {0};
    rec.rundir = rundir;
    rec.option = mode_option[mode];
    rec.value = value;
    rec.target_step = -1;
    int lockfd = -1, dirlockfd = -1;
    int rc = lock_run(rundir, &lockfd, &dirlockfd, &err);
    if (rc) {
        rec.outcome = rc == TB_EBUSY ? "busy" : "failed";
        rec.error = err.msg;
        return advance_end(&rec, json, report(rc, &err));
    }
    tb_scene sc;
    tb_sim s;
    char ck[TB_PATH_MAX + 64], ck_from[TB_PATH_MAX + 64] = "";
    rc = open_run(rundir, &sc, &s, ck, sizeof ck, &err);
    double read_seconds = monotonic_seconds() - t_start;
    if (!rc) {
        snprintf(ck_from, sizeof ck_from, "%s", ck);
        rec.checkpoint_from = ck_from;
        rec.sc = &sc;
        rec.s = &s;
        rec.step_from = s.step;
    }
    if (!rc) rc = check_free_space(rundir, ck, &err);
    if (rc) {
        rec.outcome = "failed";
        rec.error = err.msg;
        int status = report(rc, &err);
        advance_end(&rec, json, status);
        tb_sim_free(&s);
        close(lockfd);
        if (dirlockfd >= 0) close(dirlockfd);
        return status;
    }

    int64_t target = s.step;
    if ((mode == TO_REV || mode == REVS) && !(sc.omega > 0.0)) {
        rc = tb_fail(&err, TB_EINVAL, "%s/scene.ini: [drum] omega is 0: revolutions are "
                     "undefined; use --to-step or --steps", rundir);
    } else if (tb_sim_target_step(&s, mode == TO_REV ? TB_TARGET_TO_REV : mode == REVS ? TB_TARGET_REVS
                                  : mode == TO_STEP ? TB_TARGET_TO_STEP : TB_TARGET_STEPS,
                                  value, &target, &err)) {
        /* a request out of range is a usage error (1), not the run's fault */
        fprintf(stderr, "tumbler advance: %s\n", err.msg);
        rec.outcome = "refused";
        rec.error = err.msg;
        advance_end(&rec, json, EXIT_USAGE);
        tb_sim_free(&s);
        close(lockfd);
        if (dirlockfd >= 0) close(dirlockfd);
        return EXIT_USAGE;
    }
    if (!rc) rec.target_step = target;
    if (!rc && target <= s.step) {
        printf("nothing to do: the run is at step %lld, the request ends at step %lld\n",
               (long long)s.step, (long long)target);
        target = s.step;
    }
    tb_advance_report rep = {0};
    if (!rc) rc = tb_verlet_prepare(&s, &err);
    tb_output *out = NULL;   /* the run output: continuity check, then samples */
    if (!rc) rc = tb_output_open(&out, &s, rundir, rebuild_output, &err);
    rec.outcome = "nothing-to-do";
    if (!rc && target > s.step) {
        printf("advancing %s from step %lld (%s) to step %lld\n", rundir, (long long)s.step, ck,
               (long long)target);
        fflush(stdout);
        static checkpoint_ctx cctx;   /* static: the path buffer is large */
        cctx = (checkpoint_ctx){rundir, ck, sizeof ck, out, 0.0, 0, ""};
        tb_advance_opts opts = tb_advance_to(target);
        opts.stop = &stop_requested;
        opts.checkpoint = write_intermediate;
        opts.ctx = &cctx;
        opts.checkpoint_every = checkpoint_every;
        opts.sample = tb_output_sample;
        opts.sample_ctx = out;
        opts.threads = (int)threads;
        opts.threads_fixed = fixed_threads;
        int tty = isatty(STDOUT_FILENO);
        opts.progress = print_progress;
        opts.progress_every = progress_every >= 0.0 ? progress_every : tty ? 0.5 : 60.0;
        opts.progress_ctx = &tty;
        /* what --max-wall keeps for the final checkpoint: writing costs a
         * few times what reading did, plus a fixed reserve */
        double used = monotonic_seconds() - t_start;
        opts.max_wall = max_wall > 0.0 ? (max_wall - used > 1e-3 ? max_wall - used : 1e-3) : 0.0;
        opts.write_margin = max_wall > 0.0 ? 2.0 + 4.0 * read_seconds : 0.0;
        rc = tb_advance(&s, &opts, &rep, &err);
        if (!rc) rc = write_checkpoint(&cctx, &s, &err);
        /* the final one, or an intermediate one written before a failure */
        if (cctx.written[0]) rec.checkpoint = cctx.written;
        if (tty && rep.step1 > rep.step0) printf("\r\033[K");
        if (!rc) printf("wrote %s\n", ck);
        if (!rc && rep.stopped)
            printf("stopped early at step %lld (%s), before the requested step %lld; "
                   "re-issue the request to continue\n", (long long)s.step,
                   rep.stopped == TB_STOP_SIGNAL ? "signal" : "--max-wall", (long long)target);
        rep.wall_seconds = monotonic_seconds() - t_start;
        rep.write_seconds = cctx.write_seconds;
        rep.writes = cctx.writes;
        tb_advance_print(&rep, rc ? stderr : stdout);
        rec.rep = &rep;
        rec.outcome = rep.stopped ? "stopped" : "advanced";
    }
    if (rc) {
        rec.outcome = "failed";
        rec.error = err.msg;
    }
    int status = report(rc, &err);
    if (!rc && rep.stopped) status = EXIT_STOPPED;
    advance_end(&rec, json, status);
    tb_output_free(out);
    tb_sim_free(&s);
    close(lockfd);
    if (dirlockfd >= 0) close(dirlockfd);
    return status;
}

static int cmd_info(int argc, char **argv)
{
    if (wants_help(argc, argv)) { fputs(usage_info, stdout); return 0; }
    int json = argc > 0 && !strcmp(argv[0], "--json");
    if (json) { argc--; argv++; }
    if (argc != 1) { fputs(usage_info, stderr); return EXIT_USAGE; }
    tb_error err = {{0}};
    tb_scene sc;
    tb_sim s;
    char ck[TB_PATH_MAX + 64];
    int rc = open_run(argv[0], &sc, &s, ck, sizeof ck, &err);
    if (rc) return report(rc, &err);
    rc = tb_verlet_prepare(&s, &err);
    if (!rc) {
        tb_energy e = tb_energy_compute(&s);
        char hash[33];
        tb_state_hash(&s, hash);
        if (json) {
            if (tb_record_info(stdout, &build_id, argv[0], ck, &sc, &s, &e, hash) != 0)
                rc = tb_fail(&err, TB_EIO, "info: cannot write to stdout: %s", strerror(errno));
            tb_sim_free(&s);
            return report(rc, &err);
        }
        printf("checkpoint: %s\n", ck);
        printf("step: %lld\ntime: %.10g\n", (long long)s.step, tb_sim_time(&s));
        if (sc.omega > 0.0)
            printf("revolutions: %lld of %lld\n", (long long)tb_sim_revs_done(&s),
                   (long long)sc.revolutions);
        else
            printf("revolutions: 0 (omega = 0)\n");
        print_species_counts(&s, stdout);
        printf("dt: %.10g\n", s.dt);
        printf("energy: kinetic %.10g rotational %.10g potential %.10g elastic %.10g\n",
               e.kinetic, e.rotational, e.potential, e.elastic);
        printf("state-hash: %s\n", hash);
    }
    tb_sim_free(&s);
    return report(rc, &err);
}

int main(int argc, char **argv)
{
    /* HDF5 1.10 leaks internal blocks when a metadata checksum fails (a
     * refused checkpoint; every id of ours is closed), and its shutdown at
     * exit then loops and prints "infinite loop closing library". Nothing
     * is left open to flush at exit (files are closed, or built in memory
     * and written by us), so skip that shutdown. */
    H5dont_atexit();
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(usage_main, argc < 2 ? stderr : stdout);
        return argc < 2 ? EXIT_USAGE : 0;
    }
    if (!strcmp(argv[1], "--version")) return print_version();
    const char *cmd = argv[1];
    if (!strcmp(cmd, "init")) return cmd_init(argc - 2, argv + 2);
    if (!strcmp(cmd, "advance")) return cmd_advance(argc - 2, argv + 2);
    if (!strcmp(cmd, "info")) return cmd_info(argc - 2, argv + 2);
    if (!strcmp(cmd, "export")) return tb_cli_export(argc - 2, argv + 2);
    if (!strcmp(cmd, "import-lammps")) return tb_cli_import_lammps(argc - 2, argv + 2);
    fprintf(stderr, "tumbler: unknown command '%s'\n%s", cmd, usage_main);
    return EXIT_USAGE;
}
