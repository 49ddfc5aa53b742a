/* The XDMF sidecar (xdmf.h). One uniform grid per frame in a temporal
 * collection: a Polyvertex topology of the N particles, the geometry a
 * hyperslab (frame t, all particles, xyz) of run.h5's position/value, the
 * frame's time, and as point data species, diameter and id (run.h5's
 * time-independent datasets) and, for frames that recorded them, the
 * velocities (a hyperslab of velocity/value). XDMF 2, because ParaView
 * 5.11's Xdmf3 readers do not apply hyperslabs (its legacy "XDMF Reader"
 * and VisIt's do). The frame times are read from the segments; the frame
 * and velocity indices follow run.h5's mapping (tb_run_index_use). */
#include "xdmf.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "h5md.h"
#include "h5util.h"
#include "h5zstd.h"
#include "run_index.h"

#define TB_XDMF_HASH_TAG "segments_hash "

/* The t values of dataset name in the segment at path, into out. */
static int read_column(const char *path, const char *name, hid_t mtype, int64_t t, void *out)
{
    hid_t fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (fid < 0) return -1;
    hid_t d = H5Dopen2(fid, name, H5P_DEFAULT);
    hid_t sp = d >= 0 ? H5Dget_space(d) : -1;
    int ok = sp >= 0 && H5Sget_simple_extent_npoints(sp) == t &&
             H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0;
    if (sp >= 0) H5Sclose(sp);
    if (d >= 0) H5Dclose(d);
    H5Fclose(fid);
    return ok ? 0 : -1;
}

static void hyperslab(FILE *f, const char *indent, int64_t t, int64_t n, int64_t total,
                      const char *dataset)
{
    fprintf(f,
            "%s<DataItem ItemType=\"HyperSlab\" Dimensions=\"%lld 3\" Type=\"HyperSlab\">\n"
            "%s  <DataItem Dimensions=\"3 3\" NumberType=\"Int\" Format=\"XML\">%lld 0 0 1 1 1 1 %lld 3</DataItem>\n"
            "%s  <DataItem Dimensions=\"%lld %lld 3\" NumberType=\"Float\" Precision=\"4\" "
            "Format=\"HDF\">run.h5:%s</DataItem>\n"
            "%s</DataItem>\n",
            indent, (long long)n, indent, (long long)t, (long long)n, indent, (long long)total,
            (long long)n, dataset, indent);
}

static void static_attr(FILE *f, const char *name, const char *type, int precision, int64_t n)
{
    fprintf(f,
            "      <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            "        <DataItem Dimensions=\"%lld\" NumberType=\"%s\" Precision=\"%d\" "
            "Format=\"HDF\">run.h5:/particles/all/%s</DataItem>\n"
            "      </Attribute>\n",
            name, (long long)n, type, precision, name);
}

/* The grids of one segment's frames: pos0 / vel0 their first index in
 * run.h5's position / velocity (vel0 < 0: none recorded). */
static int segment_grids(FILE *f, const char *path, const tb_segment_probe *pr, int64_t pos0,
                         int64_t frames, int64_t vel0, int64_t nvel, int64_t n)
{
    int64_t t = pr->series[TB_SERIES_POSITION].t;
    int64_t *step = malloc((size_t)t * sizeof *step);
    double *time = malloc((size_t)t * sizeof *time);
    int rc = !step || !time ||
             read_column(path, "/particles/all/position/step", H5T_NATIVE_INT64, t, step) ||
             read_column(path, "/particles/all/position/time", H5T_NATIVE_DOUBLE, t, time);
    for (int64_t q = 0; q < t && !rc; q++) {
        fprintf(f, "    <Grid Name=\"step %lld\" GridType=\"Uniform\">\n", (long long)step[q]);
        fprintf(f, "      <Time Value=\"%.17g\"/>\n", time[q]);
        fprintf(f, "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%lld\" "
                   "NodesPerElement=\"1\"/>\n", (long long)n);
        fprintf(f, "      <Geometry GeometryType=\"XYZ\">\n");
        hyperslab(f, "        ", pos0 + q, n, frames, "/particles/all/position/value");
        fprintf(f, "      </Geometry>\n");
        static_attr(f, "species", "Int", 4, n);
        static_attr(f, "diameter", "Float", 8, n);
        static_attr(f, "id", "Int", 4, n);
        if (vel0 >= 0) {
            fprintf(f, "      <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n");
            hyperslab(f, "        ", vel0 + q, n, nvel, "/particles/all/velocity/value");
            fprintf(f, "      </Attribute>\n");
        }
        fprintf(f, "    </Grid>\n");
    }
    free(step);
    free(time);
    return rc;
}

int tb_xdmf_write(const tb_sim *s, const char *outdir, const tb_segment_probe *pr, char *use,
                  const char *tmp, const char *hex, tb_error *err)
{
    int64_t nseg = s->nsegments;
    char *vuse = calloc((size_t)(nseg ? nseg : 1), 1);
    if (!vuse) return tb_fail(err, TB_ENOMEM, "cannot write XDMF sidecar %s: out of memory", tmp);
    int64_t ref;
    int64_t frames = tb_run_index_use(TB_SERIES_POSITION, s, pr, use, &ref, NULL, NULL);
    int64_t nvel = tb_run_index_use(TB_SERIES_VELOCITY, s, pr, vuse, NULL, NULL, NULL);
    int64_t n = ref >= 0 ? pr[ref].series[TB_SERIES_POSITION].dims[1] : 0;

    int fd = tb_create_exclusive(tmp);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        int e = errno;
        if (fd >= 0) close(fd);
        free(vuse);
        return tb_fail(err, TB_EIO, "cannot write XDMF sidecar %s: %s", tmp, strerror(e));
    }
    fprintf(f, "<?xml version=\"1.0\" ?>\n");
    fprintf(f, "<!-- tumbler: the frames of run.h5 (docs/output.md); " TB_XDMF_HASH_TAG "%s -->\n", hex);
    fprintf(f, "<Xdmf Version=\"2.0\">\n  <Domain>\n");
    fprintf(f, "  <Grid Name=\"frames\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    int rc = TB_OK;
    if (tb_h5zstd_register() < 0)
        rc = tb_fail(err, TB_EIO, "cannot write XDMF sidecar %s: the zstd HDF5 filter did not register", tmp);
    tb_h5_quiet q;
    tb_h5_quiet_begin(&q);
    int64_t pos0 = 0, vel0 = 0;
    for (int64_t i = 0; i < nseg && !rc; i++) {
        if (!use[i]) {
            if (vuse[i]) vel0 += pr[i].series[TB_SERIES_VELOCITY].t;
            continue;
        }
        int64_t t = pr[i].series[TB_SERIES_POSITION].t;
        /* velocities of the same frames: recorded with them, so equal counts */
        int v = vuse[i] && pr[i].series[TB_SERIES_VELOCITY].t == t;
        char path[TB_PATH_MAX + 128];
        snprintf(path, sizeof path, "%s/%s", outdir, s->segments[i].name);
        if (segment_grids(f, path, &pr[i], pos0, frames, v ? vel0 : -1, nvel, n)) {
            char h5[400];
            rc = tb_fail(err, TB_EIO, "cannot write XDMF sidecar %s: the frame steps and times of "
                         "segment %s do not read: %s", tmp, path, tb_h5_error(h5, sizeof h5));
        }
        pos0 += t;
        if (vuse[i]) vel0 += pr[i].series[TB_SERIES_VELOCITY].t;
    }
    tb_h5_quiet_end(&q);
    free(vuse);
    fprintf(f, "  </Grid>\n  </Domain>\n</Xdmf>\n");
    if (fflush(f) != 0 && !rc)
        rc = tb_fail(err, TB_EIO, "cannot write XDMF sidecar %s: %s", tmp, strerror(errno));
    if (fclose(f) != 0 && !rc)
        rc = tb_fail(err, TB_EIO, "cannot write XDMF sidecar %s: %s", tmp, strerror(errno));
    return rc;
}

int tb_xdmf_current(const char *path, const char *hex)
{
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char head[512];
    size_t got = fread(head, 1, sizeof head - 1, f);
    fclose(f);
    head[got] = '\0';
    char want[64];
    snprintf(want, sizeof want, TB_XDMF_HASH_TAG "%s -->", hex);
    return strstr(head, want) != NULL;
}
