#include "export.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "checkpoint.h"
#include "h5util.h"

/* LAMMPS's sphere mass (pi/6) d^3 rho equals tumbler's m = d^3 (MODEL.md) */
#define TB_LAMMPS_DENSITY (6.0 / M_PI)

static const tb_vec3 zero3 = {0.0, 0.0, 0.0};

static double revolutions_at(const tb_scene *sc, double time)
{
    return sc->omega > 0.0 ? time * sc->omega / (2.0 * M_PI) : 0.0;
}

int tb_export_csv(FILE *out, const tb_frame *fr, const tb_scene *sc)
{
    fprintf(out, "species,d,x,y,z,vx,vy,vz,wx,wy,wz\n");
    for (int64_t p = 0; p < fr->n; p++) {
        tb_vec3 x = fr->pos[p], v = fr->vel ? fr->vel[p] : zero3, w = fr->omega ? fr->omega[p] : zero3;
        fprintf(out, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                sc->species[fr->species[p]].name, fr->diameter[p], x.x, x.y, x.z, v.x, v.y, v.z, w.x,
                w.y, w.z);
    }
    return ferror(out) ? TB_EIO : TB_OK;
}

/* Extended XYZ as OVITO and ASE read it: the cell is the drum's bounding
 * box (Lattice, Origin: the axis at x = y = 0), not periodic. The species
 * and the position first, so that a reader of plain XYZ (name x y z)
 * reads them too. */
int tb_export_xyz(FILE *out, const tb_frame *fr, const tb_scene *sc)
{
    double D = sc->diameter, L = sc->length, R = 0.5 * D;
    fprintf(out, "%lld\n", (long long)fr->n);
    fprintf(out, "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 %.17g\" Origin=\"%.17g %.17g 0\" "
            "Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:diameter:R:1%s%s Time=%.17g "
            "step=%lld revolution=%.17g dt=%.17g pbc=\"F F F\"\n", D, D, L, -R, -R,
            fr->vel ? ":velo:R:3" : "", fr->omega ? ":omega:R:3" : "", fr->time, (long long)fr->step,
            revolutions_at(sc, fr->time), fr->dt);
    for (int64_t p = 0; p < fr->n; p++) {
        tb_vec3 x = fr->pos[p];
        fprintf(out, "%s %.17g %.17g %.17g %d %.17g %.17g", sc->species[fr->species[p]].name, x.x, x.y,
                x.z, fr->id[p], 0.5 * fr->diameter[p], fr->diameter[p]);
        if (fr->vel) fprintf(out, " %.17g %.17g %.17g", fr->vel[p].x, fr->vel[p].y, fr->vel[p].z);
        if (fr->omega) fprintf(out, " %.17g %.17g %.17g", fr->omega[p].x, fr->omega[p].y, fr->omega[p].z);
        fputc('\n', out);
    }
    return ferror(out) ? TB_EIO : TB_OK;
}

static double largest_diameter(const tb_frame *fr)
{
    double dmax = 0.0;
    for (int64_t p = 0; p < fr->n; p++) dmax = fmax(dmax, fr->diameter[p]);
    return dmax;
}

static void print_types(FILE *out, const tb_scene *sc)
{
    fprintf(out, "# types:");
    for (int c = 0; c < sc->nspecies; c++)
        fprintf(out, "%s %d = %s", c ? "," : "", c + 1, sc->species[c].name);
    fprintf(out, " (the scene's [species] in file order)\n");
}

/* atom_style sphere: "id type diameter density x y z"; ids are tumbler's
 * id + 1 (LAMMPS counts from 1); the box is the drum's bounding box with a
 * margin of the largest diameter, so that with fixed boundaries (f f f)
 * no particle pressed into a wall is lost at a face. Comments in the
 * header carry what the data format has no place for (read_data skips
 * them). */
int tb_export_lammps(FILE *out, const tb_frame *fr, const tb_scene *sc, const char *rundir)
{
    double R = 0.5 * sc->diameter, L = sc->length, pad = largest_diameter(fr);
    fprintf(out, "LAMMPS data file: tumbler run %s, step %lld, time %.17g, revolution %.6f\n", rundir,
            (long long)fr->step, fr->time, revolutions_at(sc, fr->time));
    fprintf(out, "# from %s (tumbler export); atom_style sphere, units lj, boundary f f f\n", fr->source);
    fprintf(out, "# dt = %.17g (the run's time step: timestep in the input snippet beside this file)\n",
            fr->dt);
    print_types(out, sc);
    fprintf(out, "# drum: diameter %.17g, length %.17g, axis z through x = y = 0, end plates z = 0 and "
            "z = length, omega %.17g about +z, gravity %.17g along -y\n", sc->diameter, L, sc->omega,
            sc->gravity);
    fprintf(out, "# density 6/pi: LAMMPS's mass (pi/6) d^3 rho is tumbler's m = d^3\n");
    fprintf(out, "# velocities: %s; angular velocities: %s\n",
            fr->vel ? (fr->omega ? "the checkpoint's" : "the frame's (float32)")
                    : "not recorded in this frame (zero)",
            fr->omega ? "the checkpoint's" : "not recorded in frames (zero)");
    fprintf(out, "\n%lld atoms\n%d atom types\n\n", (long long)fr->n, sc->nspecies);
    fprintf(out, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n", -R - pad, R + pad,
            -R - pad, R + pad, -pad, L + pad);
    fprintf(out, "\nAtoms # sphere\n\n");
    for (int64_t p = 0; p < fr->n; p++)
        fprintf(out, "%lld %d %.17g %.17g %.17g %.17g %.17g\n", (long long)fr->id[p] + 1,
                fr->species[p] + 1, fr->diameter[p], TB_LAMMPS_DENSITY, fr->pos[p].x, fr->pos[p].y,
                fr->pos[p].z);
    fprintf(out, "\nVelocities\n\n");
    for (int64_t p = 0; p < fr->n; p++) {
        tb_vec3 v = fr->vel ? fr->vel[p] : zero3, w = fr->omega ? fr->omega[p] : zero3;
        fprintf(out, "%lld %.17g %.17g %.17g %.17g %.17g %.17g\n", (long long)fr->id[p] + 1, v.x, v.y,
                v.z, w.x, w.y, w.z);
    }
    return ferror(out) ? TB_EIO : TB_OK;
}

int tb_export_lammps_input(FILE *out, const tb_frame *fr, const tb_scene *sc, const char *data_name)
{
    fprintf(out, "# LAMMPS input for %s (tumbler export, step %lld): the run's time step, drum and\n"
            "# types. The contact law and the walls as LAMMPS commands: bench/lammps/state2data.py\n"
            "# (docs/performance.md, \"LAMMPS baseline\").\n", data_name, (long long)fr->step);
    print_types(out, sc);
    fprintf(out, "units           lj\natom_style      sphere\nboundary        f f f\n"
            "comm_modify     vel yes\nread_data       %s\n", data_name);
    fprintf(out, "variable        dt equal %.17g\nvariable        R equal %.17g\n"
            "variable        L equal %.17g\nvariable        omega equal %.17g\n"
            "variable        g equal %.17g\ntimestep        ${dt}\n", fr->dt, 0.5 * sc->diameter,
            sc->length, sc->omega, sc->gravity);
    for (int c = 0; c < sc->nspecies; c++)
        fprintf(out, "group           %s type %d\n", sc->species[c].name, c + 1);
    return ferror(out) ? TB_EIO : TB_OK;
}

/* A LAMMPS text dump snapshot as dump custom writes it by default: the
 * items in their fixed order (readers such as MDAnalysis read them by
 * position, so no ITEM: TIME: the time is the step times dt). OVITO reads
 * "radius" as the particles' radius; the box is the drum's bounding box.
 * Frames follow one another in one file. */
int tb_export_dump(FILE *out, const tb_frame *fr, const tb_scene *sc)
{
    double R = 0.5 * sc->diameter;
    fprintf(out, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%lld\n", (long long)fr->step,
            (long long)fr->n);
    fprintf(out, "ITEM: BOX BOUNDS ff ff ff\n%.17g %.17g\n%.17g %.17g\n0 %.17g\n", -R, R, -R, R,
            sc->length);
    fprintf(out, "ITEM: ATOMS id type radius x y z%s%s\n", fr->vel ? " vx vy vz" : "",
            fr->omega ? " omegax omegay omegaz" : "");
    for (int64_t p = 0; p < fr->n; p++) {
        tb_vec3 x = fr->pos[p];
        fprintf(out, "%lld %d %.17g %.17g %.17g %.17g", (long long)fr->id[p] + 1, fr->species[p] + 1,
                0.5 * fr->diameter[p], x.x, x.y, x.z);
        if (fr->vel) fprintf(out, " %.17g %.17g %.17g", fr->vel[p].x, fr->vel[p].y, fr->vel[p].z);
        if (fr->omega) fprintf(out, " %.17g %.17g %.17g", fr->omega[p].x, fr->omega[p].y, fr->omega[p].z);
        fputc('\n', out);
    }
    return ferror(out) ? TB_EIO : TB_OK;
}

/* ---- the command ---------------------------------------------------------- */

static const char *usage =
    "usage: tumbler export RUNDIR [--at REV [--nearest] | --step S [--nearest] | --at last | --all]\n"
    "                      [--csv FILE] [--xyz FILE] [--lammps FILE] [--dump FILE]\n"
    "Writes a state of the run, exactly (%.17g), in any of these formats:\n"
    "  --csv FILE     the fill CSV of a scene's [fill] particles\n"
    "                 (species,d,x,y,z,vx,vy,vz,wx,wy,wz)\n"
    "  --xyz FILE     extended XYZ (OVITO, ASE): species, id, position, radius,\n"
    "                 diameter, velocities where recorded; time in the comment line\n"
    "  --lammps FILE  a LAMMPS data file (atom_style sphere, types = the scene's\n"
    "                 species in order, dt and the types in its header comments) and\n"
    "                 an input snippet beside it (FILE without .data, plus .in)\n"
    "  --dump FILE    a LAMMPS text dump (id type radius x y z [vx vy vz]; OVITO)\n"
    "The state: by default the newest checkpoint (float64, with angular velocities);\n"
    "  --at REV       the frame recorded at the end of revolution REV (output/run.h5,\n"
    "                 and the segments past it); --at last: the newest frame\n"
    "  --step S       the frame recorded at step S\n"
    "  --nearest      the recorded frame nearest to --at REV or --step S if none is there\n"
    "  --all          every recorded frame, one after another (--xyz and --dump only)\n"
    "Frames hold float32 positions (and velocities with frame_velocities = yes),\n"
    "no angular velocities (written as zero).\n";

static int exit_of(int rc)
{
    return rc == TB_OK ? 0 : rc == TB_EINVAL ? 2 : 3;
}

static int parse_i64(const char *t, int64_t *v)
{
    char *end;
    errno = 0;
    long long x = strtoll(t, &end, 10);
    if (errno || end == t || *end || x < 0) return 0;
    *v = x;
    return 1;
}

/* The formats, in the order they are written. */
enum { OUT_CSV, OUT_XYZ, OUT_LAMMPS, OUT_LAMMPS_IN, OUT_DUMP, NOUT };

typedef struct out_file {
    const char *path;
    char own[TB_PATH_MAX + 8];   /* the input snippet's name */
    FILE *f;
} out_file;

static int write_one(int k, FILE *f, const tb_frame *fr, const tb_scene *sc, const char *rundir,
                     const char *data_name)
{
    switch (k) {
    case OUT_CSV: return tb_export_csv(f, fr, sc);
    case OUT_XYZ: return tb_export_xyz(f, fr, sc);
    case OUT_LAMMPS: return tb_export_lammps(f, fr, sc, rundir);
    case OUT_LAMMPS_IN: return tb_export_lammps_input(f, fr, sc, data_name);
    default: return tb_export_dump(f, fr, sc);
    }
}

/* Created exclusively (h5util.h): never through a planted symlink. */
static int open_outputs(out_file *o, tb_error *err)
{
    for (int k = 0; k < NOUT; k++) {
        if (!o[k].path) continue;
        int fd = tb_create_exclusive(o[k].path);
        o[k].f = fd >= 0 ? fdopen(fd, "w") : NULL;
        if (!o[k].f) {
            int e = errno;
            if (fd >= 0) close(fd);
            return tb_fail(err, TB_EIO, "%s: cannot write: %s", o[k].path, strerror(e));
        }
    }
    return TB_OK;
}

/* Closes every output; on failure (rc, or now) removes them all, so that no
 * partial export looks whole. */
static int close_outputs(out_file *o, int rc, tb_error *err)
{
    for (int k = 0; k < NOUT; k++) {
        if (!o[k].f) continue;
        int bad = ferror(o[k].f);
        if ((fclose(o[k].f) || bad) && !rc)
            rc = tb_fail(err, TB_EIO, "%s: write failed: %s", o[k].path, strerror(errno));
        o[k].f = NULL;
    }
    for (int k = 0; k < NOUT; k++) {
        if (!o[k].path) continue;
        if (rc) unlink(o[k].path);
        else printf("wrote %s\n", o[k].path);
    }
    return rc;
}

/* The frame the request names, or an error that lists what there is. */
static int pick_frame(const tb_frame_list *fl, const tb_scene *sc, const char *rundir, int at_last,
                      int have_rev, int64_t rev, int64_t step, int nearest, int64_t *k, tb_error *err)
{
    char where[TB_PATH_MAX * 2 + 128];
    if (fl->nsegments_read)
        snprintf(where, sizeof where, "%s%s and %d segment file(s) past it", fl->index_path,
                 fl->index_ok ? "" : " (missing or unreadable)", fl->nsegments_read);
    else
        snprintf(where, sizeof where, "%s%s", fl->index_path, fl->index_ok ? "" : " (missing or unreadable)");
    if (fl->n == 0)
        return tb_fail(err, TB_EINVAL, "%s: no frame recorded (%s); the scene's [output] frame_every "
                       "or frame_every_steps records them (docs/output.md)", rundir, where);
    if (at_last) { *k = fl->n - 1; return TB_OK; }
    if (have_rev) {
        tb_sim clock;
        memset(&clock, 0, sizeof clock);
        clock.scene = *sc;
        clock.dt = fl->dt;
        if (!(sc->omega > 0.0))
            return tb_fail(err, TB_EINVAL, "%s/scene.ini: [drum] omega is 0: revolutions are undefined; "
                           "use --step", rundir);
        if (!(fl->dt > 0.0))
            return tb_fail(err, TB_EINVAL, "%s: no dt recorded: cannot place revolution %lld", where,
                           (long long)rev);
        step = tb_sim_rev_end_step(&clock, rev);
    }
    *k = tb_frames_find(fl, step);
    if (*k >= 0) return TB_OK;
    /* the nearest: the first at or after step, or the one before */
    int64_t lo = 0, hi = fl->n;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (fl->f[mid].step < step) lo = mid + 1;
        else hi = mid;
    }
    int64_t best = lo >= fl->n ? fl->n - 1
                 : lo > 0 && step - fl->f[lo - 1].step <= fl->f[lo].step - step ? lo - 1 : lo;
    if (nearest) {
        *k = best;
        fprintf(stderr, "tumbler export: note: no frame at step %lld; the nearest is at step %lld "
                "(revolution %.6f)\n", (long long)step, (long long)fl->f[best].step,
                revolutions_at(sc, fl->f[best].time));
        return TB_OK;
    }
    char asked[96];
    if (have_rev) snprintf(asked, sizeof asked, "revolution %lld (step %lld)", (long long)rev, (long long)step);
    else snprintf(asked, sizeof asked, "step %lld", (long long)step);
    return tb_fail(err, TB_EINVAL, "%s: no frame at %s: %lld frames, steps %lld..%lld (revolutions "
                   "%.6f..%.6f); the nearest is at step %lld (revolution %.6f): give --nearest, "
                   "--step or another --at", where, asked, (long long)fl->n, (long long)fl->f[0].step,
                   (long long)fl->f[fl->n - 1].step, revolutions_at(sc, fl->f[0].time),
                   revolutions_at(sc, fl->f[fl->n - 1].time), (long long)fl->f[best].step,
                   revolutions_at(sc, fl->f[best].time));
}

/* FILE.data -> FILE.in; any other name: FILE.in appended */
static void snippet_name(const char *data, char *out, size_t len)
{
    size_t n = strlen(data);
    if (n > 5 && !strcmp(data + n - 5, ".data")) snprintf(out, len, "%.*s.in", (int)(n - 5), data);
    else snprintf(out, len, "%s.in", data);
}

static void print_state(const tb_frame *fr, const tb_scene *sc)
{
    printf("state: step %lld, time %.10g, revolution %.6f, %lld particles, from %s\n",
           (long long)fr->step, fr->time, revolutions_at(sc, fr->time), (long long)fr->n, fr->source);
}

int tb_cli_export(int argc, char **argv)
{
    for (int a = 0; a < argc; a++)
        if (!strcmp(argv[a], "--help") || !strcmp(argv[a], "-h")) { fputs(usage, stdout); return 0; }
    if (argc < 1 || argv[0][0] == '-') { fputs(usage, stderr); return 1; }
    const char *rundir = argv[0];
    out_file o[NOUT];
    memset(o, 0, sizeof o);
    int have_rev = 0, have_step = 0, at_last = 0, nearest = 0, all = 0;
    int64_t rev = 0, step = 0;
    for (int a = 1; a < argc; a++) {
        const char *opt = argv[a];
        if (!strcmp(opt, "--nearest")) { nearest = 1; continue; }
        if (!strcmp(opt, "--all")) { all = 1; continue; }
        if (a + 1 >= argc) {
            fprintf(stderr, "tumbler export: %s needs a value\n%s", opt, usage);
            return 1;
        }
        const char *val = argv[++a];
        if (!strcmp(opt, "--csv")) o[OUT_CSV].path = val;
        else if (!strcmp(opt, "--xyz")) o[OUT_XYZ].path = val;
        else if (!strcmp(opt, "--lammps")) o[OUT_LAMMPS].path = val;
        else if (!strcmp(opt, "--dump")) o[OUT_DUMP].path = val;
        else if (!strcmp(opt, "--at")) {
            if (!strcmp(val, "last")) at_last = 1;
            else if (parse_i64(val, &rev)) have_rev = 1;
            else {
                fprintf(stderr, "tumbler export: --at needs a revolution (an integer >= 0) or last, "
                        "got %s\n", val);
                return 1;
            }
        } else if (!strcmp(opt, "--step")) {
            if (!parse_i64(val, &step)) {
                fprintf(stderr, "tumbler export: --step needs an integer >= 0, got %s\n", val);
                return 1;
            }
            have_step = 1;
        } else {
            fprintf(stderr, "tumbler export: unknown option %s\n%s", opt, usage);
            return 1;
        }
    }
    if (have_rev + have_step + at_last + all > 1 || (nearest && !have_rev && !have_step)) {
        fprintf(stderr, "tumbler export: give one of --at REV, --at last, --step S, --all (--nearest "
                "with --at REV or --step S)\n");
        return 1;
    }
    if (all && (o[OUT_CSV].path || o[OUT_LAMMPS].path)) {
        fprintf(stderr, "tumbler export: --all writes every frame into --xyz or --dump; a fill CSV or "
                "a LAMMPS data file holds one state\n");
        return 1;
    }
    if (!o[OUT_CSV].path && !o[OUT_XYZ].path && !o[OUT_LAMMPS].path && !o[OUT_DUMP].path) {
        fprintf(stderr, "tumbler export: nothing to write: give --csv, --xyz, --lammps or --dump\n%s",
                usage);
        return 1;
    }
    const char *data_name = NULL;
    if (o[OUT_LAMMPS].path) {
        snippet_name(o[OUT_LAMMPS].path, o[OUT_LAMMPS_IN].own, sizeof o[OUT_LAMMPS_IN].own);
        o[OUT_LAMMPS_IN].path = o[OUT_LAMMPS_IN].own;
        const char *base = strrchr(o[OUT_LAMMPS].path, '/');
        data_name = base ? base + 1 : o[OUT_LAMMPS].path;
    }

    tb_error err = {{0}};
    tb_scene sc;
    tb_frame fr;
    memset(&fr, 0, sizeof fr);
    char path[TB_PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/scene.ini", rundir);
    int rc = tb_scene_load(path, &sc, &err);
    if (rc) goto done;
    if (!(have_rev || have_step || at_last || all)) {
        tb_sim s;
        char ck[TB_PATH_MAX + 64];
        rc = tb_checkpoint_read_latest(&s, rundir, &sc, ck, sizeof ck, &err);
        if (!rc) rc = tb_frame_from_sim(&s, ck, &fr, &err);
        tb_sim_free(&s);
        if (!rc) print_state(&fr, &sc);
        if (!rc) rc = open_outputs(o, &err);
        for (int k = 0; k < NOUT && !rc; k++)
            if (o[k].f && write_one(k, o[k].f, &fr, &sc, rundir, data_name))
                rc = tb_fail(&err, TB_EIO, "%s: write failed: %s", o[k].path, strerror(errno));
        rc = close_outputs(o, rc, &err);
        goto done;
    }
    tb_frame_list fl;
    rc = tb_frames_list(rundir, &fl, &err);
    if (rc) goto done;
    int64_t k0 = 0, k1 = fl.n;   /* the frames to write */
    if (!all) {
        rc = pick_frame(&fl, &sc, rundir, at_last, have_rev, rev, step, nearest, &k0, &err);
        k1 = k0 + 1;
    } else if (fl.n == 0) {
        rc = pick_frame(&fl, &sc, rundir, 1, 0, 0, 0, 0, &k0, &err);   /* the no-frame message */
    }
    if (!rc) rc = open_outputs(o, &err);
    for (int64_t k = k0; k < k1 && !rc; k++) {
        rc = tb_frame_read(&fl, k, &sc, &fr, &err);
        if (!rc && !all) print_state(&fr, &sc);
        for (int j = 0; j < NOUT && !rc; j++)
            if (o[j].f && write_one(j, o[j].f, &fr, &sc, rundir, data_name))
                rc = tb_fail(&err, TB_EIO, "%s: write failed: %s", o[j].path, strerror(errno));
        if (k + 1 < k1) tb_frame_free(&fr);
    }
    if (!rc && all)
        printf("frames: %lld, steps %lld..%lld\n", (long long)fl.n, (long long)fl.f[0].step,
               (long long)fl.f[fl.n - 1].step);
    rc = close_outputs(o, rc, &err);
    tb_frames_list_free(&fl);
done:
    tb_frame_free(&fr);
    if (rc) fprintf(stderr, "tumbler: %s\n", err.msg);
    return exit_of(rc);
}
