/* report: every product of a run into one HTML page, DIR/index.html
 * (default RUNDIR/report/), viewable offline. The run's identity (N per
 * species, the drum, the target, the checkpoint and its state hash) is the
 * engine's own record, `tumbler info --json RUNDIR` (docs/json.md), run as
 * a child process: no second reader of scene.ini or of checkpoints here,
 * and the values are the current ones (a target raised in scene.ini shows
 * at once). Without an engine or a tumbler run (an H5MD file from another
 * code) the identity is what output/run.h5 holds and the page says why.
 * Each product runs as a child process of this binary (report_run.c) in
 * DIR, so a failing product is a failed section, with its message, and the
 * others still come out. The report fails (exit 3) only if it cannot write
 * the page. */
#include "analyze.h"
#include "report.h"
#include "report_plan.h"

#include <errno.h>
#include <hdf5.h>
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char usage[] =
    "usage: tumbler-analyze report RUNDIR [-o DIR] [--length-mm X]\n"
    "Runs every product on the run and gathers them into DIR/index.html (default\n"
    "RUNDIR/report/), with the figures, their data, the numbers and for each product\n"
    "the command that makes it again. LAST below is the last revolution with a frame:\n"
    "  spacetime; profiles --at LAST --average 10; radial --at LAST --average 10;\n"
    "  surface --species X for every species; render --at LAST --view top, bottom,\n"
    "  species:X for each species, slices:L/4,L/2,3L/4; bands; merge --event 1 if\n"
    "  bands found a merge event; health.\n"
    "--length-mm X: the MD length unit d is X mm; the page gives mm, s and rpm beside\n"
    "the MD units (the paper's conversion through g).\n"
    "The run's identity is the engine's record, tumbler info --json RUNDIR, from\n"
    "$TUMBLER, else the tumbler beside this binary or one folder up, else PATH.\n"
    "A product that fails is shown failed, with its message; the exit status is 0\n"
    "whenever the page is written (the failed products are listed on stdout), 3 if\n"
    "it cannot be, 2 if RUNDIR is not a folder.\n";

#define RP_MAX_PRODUCTS 48   /* 3 + 2 per species (16 at most) + 4 views + bands + merge, with room */

static char *read_file_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (n < cap) break;
        if (cap >= (1u << 20)) break;         /* a scene is a few kB: keep the first MB */
        char *b = realloc(buf, 2 * cap + 1);
        if (!b) break;
        buf = b;
        cap *= 2;
    }
    fclose(f);
    if (buf) buf[n] = 0;
    return buf;
}

/* The last element of a 1-D float64 series, NaN if absent or unreadable. */
static double series_last(hid_t f, const char *path, long long *count)
{
    double v = NAN;
    *count = 0;
    H5E_BEGIN_TRY {
        hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
        hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
        hsize_t n = 0;
        if (fs >= 0 && H5Sget_simple_extent_ndims(fs) == 1) H5Sget_simple_extent_dims(fs, &n, NULL);
        *count = (long long)n;
        /* the last element that is not NaN (a missing segment reads NaN) */
        for (hsize_t i = n; i-- > 0 && isnan(v);) {
            hsize_t start = i, one = 1;
            hid_t ms = H5Screate_simple(1, &one, NULL);
            if (H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &one, NULL) < 0 ||
                H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &v) < 0)
                i = 0;
            H5Sclose(ms);
        }
        if (fs >= 0) H5Sclose(fs);
        if (d >= 0) H5Dclose(d);
    } H5E_END_TRY;
    return v;
}

/* The run's identity from RUNDIR/output/run.h5; the scene's text is kept
 * to be shown, not read for values. */
static void identity_read(rp_identity *id, const char *rundir)
{
    memset(id, 0, sizeof *id);
    snprintf(id->rundir, sizeof id->rundir, "%s", rundir);
    snprintf(id->scene_path, sizeof id->scene_path, "%s/scene.ini", rundir);
    id->scene_text = read_file_text(id->scene_path);
    id->target_revs = -1;
    id->rev_reached = id->last_frame_rev = -1;

    an_run r;
    fflush(stderr);
    if (an_run_open(&r, rundir) != AN_OK) {
        rp_format(id->readerr, sizeof id->readerr,
                 "%s/output/run.h5 cannot be read (each product's section says why)", rundir);
        return;
    }
    id->nspecies = r.nspecies;
    for (int c = 0; c < r.nspecies && c < 16; c++) snprintf(id->species[c], sizeof id->species[c], "%s", r.species[c]);
    id->length = r.box[2];
    id->diameter = r.box[0];
    id->omega = r.omega;
    id->nprofiles = r.nprofiles;
    id->nframes = r.nframes;
    H5E_BEGIN_TRY {
        id->has_health = H5Lexists((hid_t)r.file, "observables", H5P_DEFAULT) > 0 &&
                         H5Lexists((hid_t)r.file, "observables/energy_residual", H5P_DEFAULT) > 0 &&
                         H5Lexists((hid_t)r.file, "observables/max_overlap", H5P_DEFAULT) > 0;
    } H5E_END_TRY;

    /* N per species: particles/all/species is written whether or not
     * frames are (the reader loads it only with frames) */
    hsize_t n = 0;
    int *sp = NULL;
    H5E_BEGIN_TRY {
        hid_t d = H5Dopen2((hid_t)r.file, "particles/all/species", H5P_DEFAULT);
        hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
        if (fs >= 0 && H5Sget_simple_extent_ndims(fs) == 1) H5Sget_simple_extent_dims(fs, &n, NULL);
        if (n > 0 && (sp = malloc(sizeof *sp * n)) != NULL &&
            H5Dread(d, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, sp) >= 0) {
            for (hsize_t p = 0; p < n; p++)
                if (sp[p] >= 0 && sp[p] < 16) id->count[sp[p]]++;
            id->nparticles = (long long)n;
        }
        if (fs >= 0) H5Sclose(fs);
        if (d >= 0) H5Dclose(d);
    } H5E_END_TRY;
    free(sp);
    if (!(id->length > 0)) {   /* the reader takes the box with the frames only */
        double box[3] = {0, 0, 0};
        H5E_BEGIN_TRY {
            hid_t d = H5Dopen2((hid_t)r.file, "particles/all/box/edges", H5P_DEFAULT);
            hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
            int three = fs >= 0 && H5Sget_simple_extent_npoints(fs) == 3;
            if (fs >= 0) H5Sclose(fs);
            if (three && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, box) >= 0) {
                id->diameter = box[0];
                id->length = box[2];
            }
            if (d >= 0) H5Dclose(d);
        } H5E_END_TRY;
    }

    /* revolutions reached: the scalars are recorded at every revolution
     * end (docs/output.md); else the newest profile or frame */
    long long cnt;
    double t = series_last((hid_t)r.file, "observables/kinetic_energy/time", &cnt);
    for (long long i = r.nprofiles; i-- > 0;)
        if (!isnan(r.profile_time[i])) { if (isnan(t) || r.profile_time[i] > t) t = r.profile_time[i]; break; }
    for (long long i = r.nframes; i-- > 0;)
        if (!isnan(r.frame_time[i])) {
            id->last_frame_rev = an_run_rev(&r, r.frame_time[i]);
            if (isnan(t) || r.frame_time[i] > t) t = r.frame_time[i];
            break;
        }
    if (!isnan(t)) {
        id->rev_reached = an_run_rev(&r, t);
        id->step_reached = r.dt > 0 ? llround(t / r.dt) : 0;
    }
    an_run_close(&r);
}

/* The engine: $TUMBLER, else tumbler beside this binary (an install's
 * bin/), else one folder up (the build tree: build/analysis/tumbler-analyze
 * and build/tumbler), else the first on PATH. 0 and a note if none. */
static int find_engine(const char *exe, char *out, size_t n, char *note, size_t nn)
{
    const char *env = getenv("TUMBLER");
    if (env && *env) {
        snprintf(out, n, "%s", env);
        if (access(out, X_OK) == 0) return 1;
        rp_format(note, nn, "TUMBLER=%s is not an executable", env);
        return 0;
    }
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s", exe);
    char *slash = strrchr(dir, '/');
    if (slash) *slash = 0;
    char up[PATH_MAX + 16];
    rp_format(out, n, "%s/tumbler", dir);
    if (access(out, X_OK) == 0) return 1;
    rp_format(up, sizeof up, "%s/../tumbler", dir);
    if (access(up, X_OK) == 0 && realpath(up, out)) return 1;
    const char *path = getenv("PATH");
    for (const char *p = path; p && *p;) {
        size_t len = strcspn(p, ":");
        if (len > 0) {
            rp_format(out, n, "%.*s/tumbler", (int)len, p);
            if (out[0] == '/' && access(out, X_OK) == 0) return 1;
        }
        p += len + (p[len] == ':');
    }
    rp_format(note, nn, "no tumbler binary found (beside %s, one folder up, or on PATH); set TUMBLER", exe);
    return 0;
}

/* A member by a dotted path ("scene.drum.length"), NULL if absent. */
static json_t *jpath(json_t *o, const char *path)
{
    char key[64];
    while (o && *path) {
        size_t len = strcspn(path, ".");
        if (len >= sizeof key) return NULL;
        memcpy(key, path, len);
        key[len] = 0;
        o = json_is_object(o) ? json_object_get(o, key) : NULL;
        path += len + (path[len] == '.');
    }
    return o;
}

/* Takes the identity from the engine's info record; 0, or -1 with the
 * missing or malformed key in the note. */
static int engine_record(rp_identity *id, const char *text)
{
    json_error_t je;
    json_t *o = text ? json_loads(text, 0, &je) : NULL;
    if (!o) {
        rp_format(id->engine_note, sizeof id->engine_note, "the engine's output is not JSON (%s, line %d, "
                  "column %d)", text ? je.text : "empty", text ? je.line : 0, text ? je.column : 0);
        return -1;
    }
    const char *bad = NULL;
    json_t *fmt = jpath(o, "format"), *ver = jpath(o, "format_version");
    json_t *step = jpath(o, "step"), *ck = jpath(o, "checkpoint"), *hash = jpath(o, "state_hash");
    json_t *n = jpath(o, "n"), *species = jpath(o, "species"), *target = jpath(o, "revolutions_target");
    json_t *len = jpath(o, "scene.drum.length"), *dia = jpath(o, "scene.drum.diameter");
    json_t *omega = jpath(o, "scene.drum.omega"), *revs = jpath(o, "revolutions");
    json_t *done = jpath(o, "revolutions_done");
    if (!json_is_string(fmt) || strcmp(json_string_value(fmt), "tumbler-info")) bad = "format (not a tumbler-info record)";
    else if (!json_is_integer(ver) || json_integer_value(ver) != 1) bad = "format_version (this report reads 1)";
    else if (!json_is_integer(step)) bad = "step";
    else if (!json_is_string(ck)) bad = "checkpoint";
    else if (!json_is_string(hash)) bad = "state_hash";
    else if (!json_is_integer(n)) bad = "n";
    else if (!json_is_array(species) || json_array_size(species) > 16) bad = "species";
    else if (!json_is_integer(target)) bad = "revolutions_target";
    else if (!json_is_number(len) || !json_is_number(dia) || !json_is_number(omega)) bad = "scene.drum";
    else if (!(json_is_number(revs) && json_is_integer(done)) && !(json_is_null(revs) && json_is_null(done)))
        bad = "revolutions, revolutions_done";
    for (size_t c = 0; !bad && c < json_array_size(species); c++) {
        json_t *name = jpath(json_array_get(species, c), "name"), *count = jpath(json_array_get(species, c), "count");
        if (!json_is_string(name) || !json_is_integer(count)) bad = "species[].name, count";
    }
    if (bad) {
        rp_format(id->engine_note, sizeof id->engine_note, "the engine's record has no usable %s", bad);
        json_decref(o);
        return -1;
    }
    id->has_engine = 1;
    snprintf(id->checkpoint, sizeof id->checkpoint, "%s", json_string_value(ck));
    snprintf(id->state_hash, sizeof id->state_hash, "%s", json_string_value(hash));
    json_t *ev = jpath(o, "engine.version"), *ec = jpath(o, "engine.commit");
    rp_format(id->engine_build, sizeof id->engine_build, "tumbler %s, git %s",
              json_is_string(ev) ? json_string_value(ev) : "?", json_is_string(ec) ? json_string_value(ec) : "?");
    id->ck_step = (long long)json_integer_value(step);
    id->ck_revs = json_is_number(revs) ? json_number_value(revs) : -1;
    id->ck_revs_done = json_is_integer(done) ? (long long)json_integer_value(done) : -1;
    id->target_revs = (double)json_integer_value(target);
    if (!id->readerr[0]) {   /* the rows the page shows when the output is readable */
        id->length = json_number_value(len);
        id->diameter = json_number_value(dia);
        id->omega = json_number_value(omega);
        id->nparticles = (long long)json_integer_value(n);
        id->nspecies = (int)json_array_size(species);
        for (int c = 0; c < id->nspecies; c++) {
            json_t *sp = json_array_get(species, (size_t)c);
            snprintf(id->species[c], sizeof id->species[c], "%s", json_string_value(jpath(sp, "name")));
            id->count[c] = (long long)json_integer_value(jpath(sp, "count"));
        }
    }
    json_decref(o);
    return 0;
}

/* Runs `ENGINE info --json RUNDIR` in dir (its output in dir/logs/) and
 * takes the identity from it; without it, engine_note says why. */
static void engine_identity(rp_identity *id, const char *exe, const char *dir)
{
    char engine[PATH_MAX];
    char scene[PATH_MAX + 16];
    snprintf(scene, sizeof scene, "%s/scene.ini", id->rundir);
    if (access(scene, F_OK) != 0) {
        rp_format(id->engine_note, sizeof id->engine_note, "not a tumbler run (no scene.ini): the identity "
                  "is what output/run.h5 holds");
        return;
    }
    if (!find_engine(exe, engine, sizeof engine, id->engine_note, sizeof id->engine_note)) return;
    rp_product *p = calloc(1, sizeof *p);
    if (!p) {
        rp_format(id->engine_note, sizeof id->engine_note, "out of memory");
        return;
    }
    snprintf(p->name, sizeof p->name, "engine-info");
    rp_product_arg(p, "info");
    rp_product_arg(p, "--json");
    rp_product_arg(p, id->rundir);
    rp_format(id->engine_cmd, sizeof id->engine_cmd, "%s info --json %s", engine, id->rundir);
    if (rp_product_run(p, engine, dir) != 0) {
        rp_format(id->engine_note, sizeof id->engine_note, "%s could not be started", engine);
    } else if (!rp_product_ok(p)) {
        /* its last stderr line: the engine's message */
        const char *e = p->err ? p->err : "";
        size_t len = strlen(e);
        while (len > 0 && e[len - 1] == '\n') len--;
        const char *line = e + len;
        while (line > e && line[-1] != '\n') line--;
        rp_format(id->engine_note, sizeof id->engine_note, "%s exited %d%s: %.*s", id->engine_cmd,
                  p->signal ? 128 + p->signal : p->status, p->signal ? " (killed)" : "",
                  (int)(e + len - line), line);
    } else {
        engine_record(id, p->out);
    }
    rp_product_free(p);
    free(p);
}

/* A revolution as an argument: integral ones without decimals. */
static void rev_arg(double rev, char *buf, size_t n)
{
    if (fabs(rev - round(rev)) < 1e-3) snprintf(buf, n, "%.0f", round(rev));
    else snprintf(buf, n, "%.6g", rev);
}

int an_report_main(int argc, char **argv)
{
    const char *rundir_arg = NULL, *dir_arg = NULL;
    double length_mm = 0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(usage, stdout);
            return AN_OK;
        } else if (!strcmp(argv[i], "-o") || !strcmp(argv[i], "--output")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "tumbler-analyze: %s needs a value\n%s", argv[i], usage);
                return AN_USAGE;
            }
            dir_arg = argv[++i];
        } else if (!strcmp(argv[i], "--length-mm")) {
            char *end = NULL;
            length_mm = i + 1 < argc ? strtod(argv[i + 1], &end) : 0;
            if (i + 1 >= argc || !end || *end || end == argv[i + 1] || !(length_mm > 0) || !isfinite(length_mm)) {
                fprintf(stderr, "tumbler-analyze: --length-mm needs a length > 0 in mm\n%s", usage);
                return AN_USAGE;
            }
            i++;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "tumbler-analyze: unknown option %s\n%s", argv[i], usage);
            return AN_USAGE;
        } else if (!rundir_arg) {
            rundir_arg = argv[i];
        } else {
            fprintf(stderr, "tumbler-analyze: unexpected argument %s\n%s", argv[i], usage);
            return AN_USAGE;
        }
    }
    if (!rundir_arg) {
        fprintf(stderr, "tumbler-analyze: missing RUNDIR\n%s", usage);
        return AN_USAGE;
    }
    char rundir[PATH_MAX], exe[PATH_MAX], dir[PATH_MAX];
    struct stat st;
    if (stat(rundir_arg, &st) != 0 || !S_ISDIR(st.st_mode) || !realpath(rundir_arg, rundir)) {
        fprintf(stderr, "tumbler-analyze: report: %s: not a run folder\n", rundir_arg);
        return AN_BAD_INPUT;
    }
    ssize_t el = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (el <= 0) {
        fprintf(stderr, "tumbler-analyze: report: /proc/self/exe: %s\n", strerror(errno));
        return AN_IO;
    }
    exe[el] = 0;
    char want[PATH_MAX + 16];
    if (dir_arg) snprintf(want, sizeof want, "%s", dir_arg);
    else snprintf(want, sizeof want, "%s/report", rundir);
    char logs[PATH_MAX + 32];
    snprintf(logs, sizeof logs, "%s/logs", want);
    if (rp_mkdir(want) != 0 || rp_mkdir(logs) != 0 || !realpath(want, dir)) {
        fprintf(stderr, "tumbler-analyze: report: cannot make the folder %s: %s\n", want, strerror(errno));
        return AN_IO;
    }

    rp_identity id;
    identity_read(&id, rundir);
    id.length_mm = length_mm;
    engine_identity(&id, exe, dir);
    char last[64] = "", lastp[64] = "";
    if (id.last_frame_rev >= 0) rev_arg(id.last_frame_rev, last, sizeof last);
    /* profiles at LAST; a run without frames: at the newest revolution */
    if (last[0]) snprintf(lastp, sizeof lastp, "%s", last);
    else if (id.rev_reached >= 0) rev_arg(id.rev_reached, lastp, sizeof lastp);

    rp_product *list = calloc(RP_MAX_PRODUCTS, sizeof *list);   /* 2.4 MB, the argument buffers: not on the stack */
    if (!list) {
        fprintf(stderr, "tumbler-analyze: report: out of memory\n");
        free(id.scene_text);
        return AN_IO;
    }
    int rc = AN_OK;
    /* the products' sections (products.c), run as planned; those planned
     * after read what the others found (merge: bands' events) */
    rp_plan plan = {list, 0, RP_MAX_PRODUCTS, &id, rundir, dir, last, lastp, -1};
    for (int after = 0; after <= 1; after++) {
        int from = plan.n;
        rp_plan_sections(&plan, after);
        for (int i = from; i < plan.n; i++) {
            rp_product *p = &list[i];
            if (p->not_run) continue;
            printf("report: %s ...\n", p->name);
            fflush(stdout);
            if (rp_product_run(p, exe, dir) != 0) { rc = AN_IO; goto out; }
        }
    }
    int n = plan.n, failed = 0;

    char page[PATH_MAX + 32], tmp[PATH_MAX + 32];
    snprintf(page, sizeof page, "%s/index.html", dir);
    snprintf(tmp, sizeof tmp, "%s/.index.html.tmp", dir);
    FILE *f = fopen(tmp, "w");
    int werr = !f || rp_html_write(f, &id, exe, dir, list, n, plan.merge_events) != 0;
    if (f && fclose(f) != 0) werr = 1;
    if (werr || rename(tmp, page) != 0) {
        fprintf(stderr, "tumbler-analyze: report: cannot write %s: %s\n", page, strerror(errno));
        unlink(tmp);
        rc = AN_IO;
        goto out;
    }

    char names[2048] = "";
    int ok = 0, skipped = 0;
    for (int i = 0; i < n; i++) {
        if (rp_product_ok(&list[i])) { ok++; continue; }
        if (list[i].skipped) { skipped++; continue; }
        failed++;
        size_t len = strlen(names);
        rp_format(names + len, sizeof names - len, "%s%s", len ? ", " : "", list[i].name);
    }
    printf("report: %d products: %d ok, %d skipped, %d failed%s%s%s\n", n, ok, skipped, failed,
           failed ? " (" : "", names, failed ? ")" : "");
    printf("wrote %s\n", page);
out:
    for (int i = 0; i < plan.n; i++) rp_product_free(&list[i]);
    free(list);
    free(id.scene_text);
    return rc;
}
