/* The MDAnalysis view of the frames (frames_view.h). What its H5MD reader
 * (MDAnalysis 2.4, coordinates/H5MD.py) needs, all within H5MD 1.0:
 * - the name ends in .h5md (it picks the reader by extension) and the
 *   particle group is "trajectory" (its minimal topology counts the atoms in
 *   particles/trajectory/position);
 * - box/edges is a time series of 3 x 3 matrices, the box vectors as rows
 *   (it reads box/edges/value[frame] as three vectors), its step and time
 *   hard links to the position's;
 * - `unit` attributes from its table on position/value, velocity/value,
 *   box/edges/value and the time datasets: "Angstrom", "Angstrom ps-1",
 *   "ps", its own units, so that it converts nothing and shows the MD-unit
 *   numbers as they are (it refuses a file without units, and has no reduced
 *   units);
 * - no /observables: it reads every observables/X/value at the frame index,
 *   and the series in run.h5 have other lengths than the frames.
 * Positions, velocities, steps and times are virtual datasets over the
 * segments, mapped as run.h5 maps them; velocities only if every segment
 * with frames has them for all its frames. */
#include "frames_view.h"

#include <stdlib.h>
#include <string.h>

#include "h5md.h"
#include "h5util.h"
#include "run_index.h"

static void dataset_unit(tb_h5w *w, hid_t g, const char *name, const char *unit)
{
    if (w->rc) return;
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0) {
        tb_h5w_fail(w, name);
        return;
    }
    tb_h5w_attr_vstr(w, d, "unit", unit);
    H5Dclose(d);
}

/* GROUP/{step,time,value} of series k as virtual datasets in g. */
static void series_vds(tb_h5w *w, hid_t g, int k, const tb_sim *s, const tb_segment_probe *pr,
                       const char *use, int64_t total, int64_t n, const char *unit)
{
    const char *src = tb_series[k].group;
    int64_t tail[2] = {n, 3};
    tb_run_index_vds(w, g, src, "step", H5T_STD_I64LE, 1, 1, NULL, total, s, pr, use, k);
    tb_run_index_vds(w, g, src, "time", H5T_IEEE_F64LE, 0, 1, NULL, total, s, pr, use, k);
    tb_run_index_vds(w, g, src, "value", tb_series_ftype(k), 0, 3, tail, total, s, pr, use, k);
    dataset_unit(w, g, "time", "ps");
    dataset_unit(w, g, "value", unit);
}

/* box/edges: T diagonal 3 x 3 matrices diag(D, D, L), step and time linked
 * to position's. */
static void box_edges(tb_h5w *w, hid_t box, hid_t pos, const tb_sim *s, int64_t frames)
{
    if (w->rc) return;
    double *e = calloc((size_t)frames * 9, sizeof *e);
    if (!e) {
        tb_h5w_fail(w, "box/edges (out of memory)");
        return;
    }
    for (int64_t t = 0; t < frames; t++) {
        e[9 * t] = e[9 * t + 4] = s->scene.diameter;
        e[9 * t + 8] = s->scene.length;
    }
    hid_t g = tb_h5w_group(w, box, "edges");
    hsize_t dims[3] = {(hsize_t)frames, 3, 3}, chunk[3] = {(hsize_t)(frames < 4096 ? frames : 4096), 3, 3};
    tb_h5w_dataset_c(w, tb_h5md_compression(s), g, "value", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, dims,
                     chunk, e);
    free(e);
    dataset_unit(w, g, "value", "Angstrom");
    if (!w->rc && (H5Lcreate_hard(pos, "step", g, "step", H5P_DEFAULT, H5P_DEFAULT) < 0 ||
                   H5Lcreate_hard(pos, "time", g, "time", H5P_DEFAULT, H5P_DEFAULT) < 0))
        tb_h5w_fail(w, "box/edges step and time links");
    if (g >= 0) H5Gclose(g);
}

int tb_frames_view_write(const tb_sim *s, const tb_segment_probe *pr, char *use, const char *tmp,
                         const char *hex, tb_error *err)
{
    tb_h5w w = {tmp, "frames view", err, TB_OK, {NULL}};
    int64_t nseg = s->nsegments;
    char *vuse = calloc((size_t)(nseg ? nseg : 1), 1);
    if (!vuse) return tb_fail(err, TB_ENOMEM, "cannot write frames view %s: out of memory", tmp);
    int64_t ref;
    int64_t frames = tb_run_index_use(TB_SERIES_POSITION, s, pr, use, &ref, NULL, NULL);
    int64_t nvel = tb_run_index_use(TB_SERIES_VELOCITY, s, pr, vuse, NULL, NULL, NULL);
    int vel = frames > 0 && nvel == frames;
    for (int64_t i = 0; i < nseg && vel; i++)
        vel = use[i] == vuse[i] &&
              (!use[i] || pr[i].series[TB_SERIES_VELOCITY].t == pr[i].series[TB_SERIES_POSITION].t);

    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    hid_t fid = tb_h5w_create(&w, tmp);
    tb_h5w_attr_str(&w, fid, "segments_hash", hex);
    tb_h5w_attr_i64(&w, fid, "nsegments", nseg);
    tb_h5w_attr_str(&w, fid, "units", "MD units (docs/output.md), labelled Angstrom and ps for "
                                      "MDAnalysis, which then converts nothing");
    tb_h5md_write_meta(&w, fid);
    hid_t p = tb_h5w_group(&w, fid, "particles");
    hid_t traj = tb_h5w_group(&w, p, "trajectory");
    hid_t box = tb_h5md_box(&w, traj);
    tb_h5md_write_static(&w, traj, s);
    if (frames > 0) {
        int64_t n = pr[ref].series[TB_SERIES_POSITION].dims[1];
        hid_t pos = tb_h5w_group(&w, traj, "position");
        series_vds(&w, pos, TB_SERIES_POSITION, s, pr, use, frames, n, "Angstrom");
        box_edges(&w, box, pos, s, frames);
        if (pos >= 0) H5Gclose(pos);
        if (vel) {
            hid_t v = tb_h5w_group(&w, traj, "velocity");
            series_vds(&w, v, TB_SERIES_VELOCITY, s, pr, vuse, frames, n, "Angstrom ps-1");
            if (v >= 0) H5Gclose(v);
        }
    }
    if (box >= 0) H5Gclose(box);
    if (traj >= 0) H5Gclose(traj);
    if (p >= 0) H5Gclose(p);
    tb_h5w_close(&w, &fid);
    tb_h5_quiet_end(&q);
    free(vuse);
    return w.rc;
}
