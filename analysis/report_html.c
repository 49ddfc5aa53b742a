/* The report's HTML page: one file, inline CSS, no script, images and data
 * linked by paths relative to the page, so the folder can be copied and
 * opened offline in any browser. */
#include "report.h"
#include "report_units.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

static const char style[] =
    "body{font-family:sans-serif;max-width:1250px;margin:1em auto;padding:0 1em;color:#222}"
    "h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}"
    "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;"
    "text-align:left;vertical-align:top}th{background:#f2f2f2}"
    "pre{background:#f6f6f6;padding:.5em;overflow-x:auto;white-space:pre-wrap;font-size:.85em}"
    "pre.cmd{background:#eef3fb}pre.msg{background:#fdecec;color:#900}"
    "figure{margin:1em 0}img{max-width:100%;height:auto;border:1px solid #ddd}"
    "figcaption{font-size:.9em;color:#444;margin-top:.3em}"
    ".ok{color:#060;font-weight:bold}.failed{color:#b00;font-weight:bold}.skipped{color:#777;font-weight:bold}"
    "section.failed-section{border-left:4px solid #b00;padding-left:.8em}";

static void esc(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
    }
}

/* A relative path as a URL: everything but unreserved characters and '/'
 * percent-encoded. */
static void url(FILE *f, const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        if ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
            strchr("-._~/", *c))
            fputc(*c, f);
        else
            fprintf(f, "%%%02X", *c);
    }
}

void rp_shell_quote(const char *s, char *buf, size_t n)
{
    int plain = *s != 0;
    for (const char *c = s; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
              strchr("-._/:,=+@%", *c)))
            plain = 0;
    if (plain) {
        snprintf(buf, n, "%s", s);
        return;
    }
    size_t j = 0;
    if (j + 1 < n) buf[j++] = '\'';
    for (const char *c = s; *c && j + 5 < n; c++) {
        if (*c == '\'') { memcpy(buf + j, "'\\''", 4); j += 4; }
        else buf[j++] = *c;
    }
    if (j + 1 < n) buf[j++] = '\'';
    buf[j] = 0;
}

static void command(FILE *f, const char *exe, const char *dir, const rp_product *p)
{
    char q[8500];
    rp_shell_quote(dir, q, sizeof q);
    fputs("cd ", f);
    esc(f, q);
    fputs(" &amp;&amp; ", f);
    rp_shell_quote(exe, q, sizeof q);
    esc(f, q);
    for (int i = 0; i < p->argc; i++) {
        rp_shell_quote(p->argv[i], q, sizeof q);
        fputc(' ', f);
        esc(f, q);
    }
}

/* stdout without its `wrote` lines, at most max_lines lines of at most
 * max_len characters each (bands prints a count per sample on one line:
 * thousands on a long run); what is cut is marked, and is in logs/. */
static void output_text(FILE *f, const char *s, int max_lines, size_t max_len)
{
    int lines = 0;
    while (s && *s) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        if (strncmp(s, "wrote ", 6)) {
            if (lines++ == max_lines) {
                fputs("[...]\n", f);
                return;
            }
            char line[4096];
            size_t keep = len < max_len ? len : max_len;
            if (keep >= sizeof line) keep = sizeof line - 1;
            snprintf(line, sizeof line, "%.*s", (int)keep, s);
            esc(f, line);
            fputs(keep < len ? " [...]\n" : "\n", f);
        }
        s += len + (e ? 1 : 0);
    }
}

static int has_suffix(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

/* A product's file is linked only if it is inside the report folder. */
static int inside(const char *path)
{
    return path[0] && path[0] != '/' && strncmp(path, "../", 3) && !strstr(path, "/../");
}

/* The first line of stderr that is not a warning: the message. */
static void first_message(FILE *f, const char *err)
{
    for (const char *s = err; s && *s;) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        char line[1024];
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1), s);
        if (len && !strstr(line, "warning:")) {
            esc(f, line);
            return;
        }
        s += len + (e ? 1 : 0);
    }
    fputs("(nothing on stderr)", f);
}

static const rp_product *find(const rp_product *ps, int n, const char *name)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(ps[i].name, name)) return &ps[i];
    return NULL;
}

/* The paper's numbers, from what the products printed. */
static void numbers(FILE *f, const rp_product *ps, int n, int merge_events)
{
    fputs("<section id=\"numbers\"><h2>The numbers</h2>\n<table>\n", f);
    const rp_product *p = find(ps, n, "radial");
    const char *a = p && rp_product_ok(p) && p->out ? strstr(p->out, "dynamic angle of repose ") : NULL;
    double ang, sd;
    fputs("<tr><th>dynamic angle of repose</th><td>", f);
    if (a && sscanf(a, "dynamic angle of repose %lf deg (sd %lf)", &ang, &sd) == 2)
        fprintf(f, "%.2f&deg; (sd %.2f&deg; over the frames; <a href=\"#radial\">radial</a>)", ang, sd);
    else
        fputs("not measured (<a href=\"#radial\">radial</a> did not succeed)", f);
    /* whether there are bands at all, before any band count or majority colour */
    p = find(ps, n, "bands");
    const char *seg = p && rp_product_ok(p) && p->out ? strstr(p->out, "bands: not yet segregated") : NULL;
    if (!seg && p && rp_product_ok(p) && p->out) seg = strstr(p->out, "bands: segregation at");
    fputs("</td></tr>\n<tr><th>segregation along the axis</th><td>", f);
    if (seg) {
        const char *end = strchr(seg, '\n');
        size_t len = end ? (size_t)(end - seg) : strlen(seg);
        char line[512];
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line - 1 ? len : sizeof line - 1), seg + 7);
        if (!strncmp(seg, "bands: not yet", 14)) fputs("<strong>", f);
        esc(f, line);
        if (!strncmp(seg, "bands: not yet", 14))
            fputs("</strong>: the space-time plot's majority colours are fluctuations of a mixed bed, not bands", f);
    } else {
        fputs("not measured (<a href=\"#bands\">bands</a> did not succeed)", f);
    }
    fputs("</td></tr>\n<tr><th>bands</th><td>", f);
    if (p && rp_product_ok(p)) {
        fputs("<pre>", f);
        output_text(f, p->out, 12, 400);
        fputs("</pre>", f);
    } else {
        fputs("not measured (<a href=\"#bands\">bands</a> did not succeed)", f);
    }
    fputs("</td></tr>\n<tr><th>merge events</th><td>", f);
    if (merge_events >= 0) fprintf(f, "%d", merge_events);
    else fputs("unknown", f);
    fputs("</td></tr>\n<tr><th>tracked fractions (event 1)</th><td>", f);
    p = find(ps, n, "merge");
    if (p && rp_product_ok(p)) {
        fputs("<pre>", f);
        output_text(f, p->out, 40, 400);
        fputs("</pre>", f);
    } else {
        fputs(p && p->skipped ? "no merge event to track" : "not measured (<a href=\"#merge\">merge</a> did not succeed)", f);
    }
    fputs("</td></tr>\n<tr><th>run health</th><td>", f);
    p = find(ps, n, "health");
    const char *h = p && rp_product_ok(p) && p->out ? strstr(p->out, "health: ") : NULL;
    if (h) {
        size_t len = strcspn(h + 8, "\n");
        char line[512];
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line - 1 ? len : sizeof line - 1), h + 8);
        if (strncmp(line, "ok", 2)) fputs("<strong>", f);
        esc(f, line);
        if (strncmp(line, "ok", 2)) fputs("</strong>", f);
        fputs(" (<a href=\"#health\">health</a>)", f);
    } else {
        fputs(p && p->skipped ? "not recorded in this file (<a href=\"#health\">health</a>)"
                              : "not measured (<a href=\"#health\">health</a> did not succeed)", f);
    }
    fputs("</td></tr>\n</table></section>\n", f);
}

static void status_cell(FILE *f, const rp_product *p)
{
    if (p->skipped) fprintf(f, "<span class=\"skipped\">skipped</span>");
    else if (p->not_run) fprintf(f, "<span class=\"failed\">not run</span>");
    else if (p->signal) fprintf(f, "<span class=\"failed\">FAILED</span> (killed by signal %d)", p->signal);
    else if (p->status) fprintf(f, "<span class=\"failed\">FAILED</span> (exit %d)", p->status);
    else fprintf(f, "<span class=\"ok\">ok</span>");
}

static void identity(FILE *f, const rp_identity *id, const char *last)
{
    fputs("<section id=\"run\"><h2>The run</h2><table>\n<tr><th>run folder</th><td>", f);
    esc(f, id->rundir);
    fputs("</td></tr>\n<tr><th>scene</th><td>", f);
    esc(f, id->scene_path);
    fputs(id->scene_text ? " (the run's copy of its scene, below)" : " (missing)", f);
    /* the scene's own description: its first comment line */
    const char *c = id->scene_text;
    while (c && *c && *c != '#' && *c != ';') {
        c = strchr(c, '\n');
        if (c) c++;
    }
    if (c && *c) {
        c++;
        while (*c == ' ') c++;
        size_t len = strcspn(c, "\n");
        char line[512];
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1), c);
        fputs("<br><i>", f);
        esc(f, line);
        fputs("</i>", f);
    }
    fputs("</td></tr>\n<tr><th>checkpoint</th><td>", f);
    if (id->has_engine) {   /* the engine's record (report.c) */
        esc(f, id->checkpoint);
        fprintf(f, ": step %lld", id->ck_step);
        if (id->ck_revs_done >= 0) fprintf(f, ", revolution %.4g (%lld completed)", id->ck_revs, id->ck_revs_done);
        fputs(", state hash <code>", f);
        esc(f, id->state_hash);
        fputs("</code><br><small>", f);
        esc(f, id->engine_cmd);
        fputs(" (", f);
        esc(f, id->engine_build);
        fputs(")</small>", f);
    } else {
        fputs("no record from the engine: ", f);
        esc(f, id->engine_note);
    }
    fputs("</td></tr>\n", f);
    if (id->readerr[0]) {
        fputs("<tr><th>output</th><td class=\"failed\">", f);
        esc(f, id->readerr);
        fputs("</td></tr>\n", f);
    } else {
        double mm = id->length_mm, g = rp_scene_gravity(id->scene_text), tu = mm > 0 ? rp_time_unit_s(mm, g) : 0;
        double period = id->omega > 0 ? 2 * M_PI / id->omega : 0;   /* MD time units */
        if (mm > 0 && period > 0)
            fprintf(f, "<tr><th>drum</th><td>length L = %.6g d (%.4g mm), diameter D = %.6g d (%.4g mm), "
                       "&omega; = %.6g (%.4g rpm, a revolution in %.4g s)</td></tr>\n",
                    id->length, id->length * mm, id->diameter, id->diameter * mm, id->omega, 60 / (period * tu),
                    period * tu);
        else
            fprintf(f, "<tr><th>drum</th><td>length L = %.6g d, diameter D = %.6g d, &omega; = %.6g</td></tr>\n",
                    id->length, id->diameter, id->omega);
        if (mm > 0)
            fprintf(f, "<tr><th>physical units</th><td>d = %.4g mm (given with --length-mm), g = %.4g: the time "
                       "unit T<sub>MD</sub> = &radic;(g d / 9806.65 mm s<sup>&minus;2</sup>) = %.4g s (the paper: "
                       "&asymp; 10<sup>&minus;2</sup> &radic;(5 L<sub>MD</sub>) s)</td></tr>\n", mm, g, tu);
        fprintf(f, "<tr><th>particles</th><td>N = %lld:", id->nparticles);
        for (int c = 0; c < id->nspecies; c++) {
            fputs(c ? ", " : " ", f);
            esc(f, id->species[c]);
            fprintf(f, " %lld", id->count[c]);
        }
        fputs("</td></tr>\n<tr><th>revolutions reached</th><td>", f);
        if (id->rev_reached >= 0) {
            fprintf(f, "%.4g (step %lld", id->rev_reached, id->step_reached);
            if (mm > 0 && period > 0) fprintf(f, "; %.4g s", id->rev_reached * period * tu);
            fputc(')', f);
        }
        else fputs("none recorded", f);
        if (id->target_revs >= 0) fprintf(f, " of the scene's %.6g", id->target_revs);
        fprintf(f, "</td></tr>\n<tr><th>samples</th><td>%lld profiles, %lld frames; "
                   "the last frame at revolution %s</td></tr>\n",
                id->nprofiles, id->nframes, last[0] ? last : "(none)");
    }
    fputs("</table>\n", f);
    if (id->scene_text) {
        fputs("<details><summary>scene.ini</summary><pre>", f);
        esc(f, id->scene_text);
        fputs("</pre></details>\n", f);
    }
    fputs("</section>\n", f);
}

/* The numbers the products printed, gathered in one table. */
static void summary(FILE *f, rp_product *ps, int n)
{
    fputs("<section id=\"summary\"><h2>Products and their numbers</h2>\n<table><tr><th>product</th>"
          "<th>status</th><th>wall time</th><th>what it printed</th></tr>\n", f);
    for (int i = 0; i < n; i++) {
        rp_product *p = &ps[i];
        fprintf(f, "<tr><td><a href=\"#%s\">%s</a></td><td>", p->name, p->name);
        status_cell(f, p);
        fputs("</td><td>", f);
        if (p->ran) fprintf(f, "%.2f s", p->seconds);
        fputs("</td><td>", f);
        if (rp_product_ok(p)) {
            fputs("<pre>", f);
            output_text(f, p->out, 4, 200);
            fputs("</pre>", f);
        } else if (p->not_run) {
            esc(f, p->not_run);
        } else {
            first_message(f, p->err);
        }
        fputs("</td></tr>\n", f);
    }
    fputs("</table></section>\n", f);
}

/* What distinguishes image fp among the several a product wrote, from its
 * name after the product's prefix: merge's OUT-{before,after}-{all,X}.png
 * (docs/analysis.md, merge), else the name's own tail. Empty if the product
 * wrote one image: its caption is the section's. */
static void image_part(const rp_product *p, const char *fp, char *buf, size_t n)
{
    buf[0] = 0;
    int pngs = 0;
    for (int i = 0; i < p->nfiles; i++) pngs += has_suffix(p->files[i], ".png");
    if (pngs < 2) return;
    const char *base = strrchr(fp, '/') ? strrchr(fp, '/') + 1 : fp;
    size_t len = strlen(p->name);
    const char *tail = !strncmp(base, p->name, len) ? base + len : base;
    if (*tail == '-') tail++;
    char t[256];
    snprintf(t, sizeof t, "%.*s", (int)(strlen(tail) > 4 ? strlen(tail) - 4 : 0), tail);
    const char *when = !strncmp(t, "before-", 7) ? "before the event" : !strncmp(t, "after-", 6) ? "after the event" : NULL;
    if (when) {
        const char *set = strchr(t, '-') + 1;
        if (!strcmp(set, "all"))
            rp_format(buf, n, "This image: every particle %s, the band edges marked.", when);
        else
            rp_format(buf, n, "This image: the tracked %s particles alone, %s.", set, when);
    } else {
        rp_format(buf, n, "This image: %s.", t[0] ? t : base);
    }
}

static void product(FILE *f, const char *exe, const char *dir, const rp_product *p)
{
    int ok = rp_product_ok(p);
    fprintf(f, "<section id=\"%s\"%s><h2>", p->name, ok || p->skipped ? "" : " class=\"failed-section\"");
    esc(f, p->title);
    fputs("</h2>\n<p>", f);
    status_cell(f, p);
    if (p->ran) fprintf(f, " in %.2f s", p->seconds);
    fputs("</p>\n", f);
    if (p->not_run) {
        fputs("<p>", f);
        esc(f, p->not_run);
        fputs("</p>\n", f);
    } else if (!ok) {
        fputs("<p>Its message:</p><pre class=\"msg\">", f);
        esc(f, p->err && p->err[0] ? p->err : "(nothing on stderr)\n");
        fputs("</pre>\n", f);
    } else if (p->err && p->err[0]) {
        fputs("<p>Warnings:</p><pre>", f);
        esc(f, p->err);
        fputs("</pre>\n", f);
    }
    int data = 0;
    for (int i = 0; i < p->nfiles; i++) {
        const char *fp = p->files[i];
        if (!has_suffix(fp, ".png")) { data = 1; continue; }
        if (!inside(fp)) continue;
        fputs("<figure><img src=\"", f);
        url(f, fp);
        fputs("\" alt=\"", f);
        esc(f, p->title);
        fputs("\"><figcaption>", f);
        esc(f, p->caption);
        char part[512];
        image_part(p, fp, part, sizeof part);
        if (part[0]) {
            fputc(' ', f);
            esc(f, part);
        }
        fputs(" <code>", f);
        esc(f, fp);
        fputs("</code></figcaption></figure>\n", f);
    }
    if (data) {
        fputs("<p>Data:", f);
        for (int i = 0; i < p->nfiles; i++) {
            if (has_suffix(p->files[i], ".png")) continue;
            fputc(' ', f);
            if (inside(p->files[i])) {
                fputs("<a href=\"", f);
                url(f, p->files[i]);
                fputs("\">", f);
                esc(f, p->files[i]);
                fputs("</a>", f);
            } else {
                esc(f, p->files[i]);
            }
        }
        fputs("</p>\n", f);
    }
    for (int i = 0; i < p->nfiles; i++)
        if (!inside(p->files[i])) {
            fputs("<p>Written outside the report folder, not linked: ", f);
            esc(f, p->files[i]);
            fputs("</p>\n", f);
        }
    if (ok && p->out) {
        fputs("<p>Output:</p><pre>", f);
        output_text(f, p->out, 200, 2000);
        fputs("</pre>\n", f);
    }
    if (p->argc) {
        fputs("<p>Made by:</p><pre class=\"cmd\">", f);
        command(f, exe, dir, p);
        fputs("</pre>\n", f);
    }
    fputs("</section>\n", f);
}

int rp_html_write(FILE *f, const rp_identity *id, const char *exe, const char *dir,
                  rp_product *products, int n, int merge_events)
{
    char last[64] = "";
    if (id->last_frame_rev >= 0) {
        if (fabs(id->last_frame_rev - round(id->last_frame_rev)) < 1e-3) snprintf(last, sizeof last, "%.0f", round(id->last_frame_rev));
        else snprintf(last, sizeof last, "%.6g", id->last_frame_rev);
    }
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>tumbler report: ", f);
    esc(f, id->rundir);
    fprintf(f, "</title>\n<style>%s</style></head><body>\n<h1>tumbler run report</h1>\n", style);
    fputs("<p>Every product of <code>tumbler-analyze</code> on this run (definitions: docs/analysis.md of "
          "tumbler). Each section gives the command that makes its files again; LAST, the revolution of the "
          "newest frame, is ", f);
    fputs(last[0] ? last : "undefined (no frames)", f);
    fputs(".</p>\n", f);
    identity(f, id, last);
    numbers(f, products, n, merge_events);
    summary(f, products, n);
    for (int i = 0; i < n; i++) product(f, exe, dir, &products[i]);
    fputs("</body></html>\n", f);
    return ferror(f) ? -1 : 0;
}
