#include "h5md.h"

#include <string.h>

#include "scene.h"

#ifndef TB_VERSION
#define TB_VERSION "unknown"
#endif

const tb_series_info tb_series[TB_NSERIES] = {
    [TB_SERIES_POSITION] = {"/particles/all/position", 3, 0, 1, "length",
                            "particle centres (float32 of the engine's float64)"},
    [TB_SERIES_VELOCITY] = {"/particles/all/velocity", 3, 0, 1, "length / time",
                            "particle velocities (float32 of the engine's float64)"},
    [TB_SERIES_AXIAL_VOLUME] = {"/observables/axial_volume", 3, 0, 0, "volume (length^3)",
                                "solid volume per species (axis 1) and axial slice (axis 2)"},
    [TB_SERIES_KINETIC] = {"/observables/kinetic_energy", 1, 0, 0, "energy",
                           "translational kinetic energy, sum of m v^2 / 2"},
    [TB_SERIES_ROTATIONAL] = {"/observables/rotational_energy", 1, 0, 0, "energy",
                              "rotational kinetic energy, sum of I w^2 / 2"},
    [TB_SERIES_POTENTIAL] = {"/observables/potential_energy", 1, 0, 0, "energy",
                             "gravitational potential energy, sum of m g y"},
    [TB_SERIES_ELASTIC] = {"/observables/elastic_energy", 1, 0, 0, "energy",
                           "normal and transverse spring energy, pairs and boundaries"},
    [TB_SERIES_RESIDUAL] = {"/observables/energy_residual", 1, 0, 0, "1",
                            "(dE - W_wall - W_growth + D) / (N m g D) since the previous sample"},
    [TB_SERIES_MAX_OVERLAP] = {"/observables/max_overlap", 1, 0, 0, "1",
                               "largest overlap / d_ij seen since the previous sample"},
    [TB_SERIES_PAIR_CONTACTS] = {"/observables/pair_contacts", 1, 1, 0, "1",
                                 "particle-particle contacts (overlap > 0) at the sample"},
    [TB_SERIES_WALL_CONTACTS] = {"/observables/wall_contacts", 1, 1, 0, "1",
                                 "particle-boundary contacts (curved wall and end plates) at the sample"},
};

hid_t tb_series_ftype(int k)
{
    return tb_series[k].is_frame ? H5T_IEEE_F32LE : tb_series[k].is_int ? H5T_STD_I64LE
                                                                        : H5T_IEEE_F64LE;
}

hid_t tb_series_mtype(int k)
{
    return tb_series[k].is_frame ? H5T_NATIVE_FLOAT : tb_series[k].is_int ? H5T_NATIVE_INT64
                                                                          : H5T_NATIVE_DOUBLE;
}

static void species_names(const tb_sim *s, char names[TB_MAX_SPECIES][TB_NAME_MAX], int *ns)
{
    memset(names, 0, TB_MAX_SPECIES * TB_NAME_MAX);
    *ns = s->scene.nspecies > 0 && s->scene.nspecies <= TB_MAX_SPECIES ? s->scene.nspecies : 0;
    for (int c = 0; c < *ns; c++) {
        memcpy(names[c], s->scene.species[c].name, TB_NAME_MAX);
        names[c][TB_NAME_MAX - 1] = '\0';
    }
}

static int write_species_names(tb_h5w *w, hid_t loc, const tb_sim *s)
{
    char names[TB_MAX_SPECIES][TB_NAME_MAX];
    int ns;
    species_names(s, names, &ns);
    if (ns == 0) return tb_h5w_attr_str(w, loc, "species_names", "");
    return tb_h5w_attr_strs(w, loc, "species_names", &names[0][0], TB_NAME_MAX, (hsize_t)ns);
}

int tb_h5md_compression(const tb_sim *s)
{
    return s->scene.output.compression == TB_COMPRESSION_DEFLATE ? TB_H5_DEFLATE : TB_H5_ZSTD;
}

int tb_h5md_write_meta(tb_h5w *w, hid_t fid)
{
    /* H5MD 1.0: /h5md with version, author and creator */
    hid_t h = tb_h5w_group(w, fid, "h5md");
    int32_t version[2] = {1, 0};
    tb_h5w_attr(w, h, "version", H5T_STD_I32LE, H5T_NATIVE_INT32, 2, version);
    hid_t g = tb_h5w_group(w, h, "author");
    tb_h5w_attr_str(w, g, "name", "tumbler");
    if (g >= 0) H5Gclose(g);
    g = tb_h5w_group(w, h, "creator");
    tb_h5w_attr_str(w, g, "name", "tumbler");
    tb_h5w_attr_str(w, g, "version", TB_VERSION);
    if (g >= 0) H5Gclose(g);
    if (h >= 0) H5Gclose(h);
    return w->rc;
}

hid_t tb_h5md_box(tb_h5w *w, hid_t all)
{
    hid_t box = tb_h5w_group(w, all, "box");
    int32_t dim = 3;
    tb_h5w_attr(w, box, "dimension", H5T_STD_I32LE, H5T_NATIVE_INT32, 0, &dim);
    const char boundary[3][5] = {"none", "none", "none"};
    tb_h5w_attr_strs(w, box, "boundary", &boundary[0][0], 5, 3);
    return box;
}

int tb_h5md_write_static(tb_h5w *w, hid_t all, const tb_sim *s)
{
    if (s->n <= 0) return w->rc;
    const int z = tb_h5md_compression(s);
    hsize_t n = (hsize_t)s->n;
    tb_h5w_dataset_c(w, z, all, "species", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, &n, &n, s->species);
    hid_t sp = w->rc ? -1 : H5Dopen2(all, "species", H5P_DEFAULT);
    if (!w->rc && sp < 0) tb_h5w_fail(w, "species");
    write_species_names(w, sp, s);
    if (sp >= 0) H5Dclose(sp);
    tb_h5w_dataset_c(w, z, all, "diameter", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &n, &n, s->diameter);
    tb_h5w_dataset_c(w, z, all, "id", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, &n, &n, s->id);
    return w->rc;
}

int tb_h5md_write_header(tb_h5w *w, hid_t fid, const tb_sim *s)
{
    const int z = tb_h5md_compression(s);
    char scene_hash[33];
    tb_scene_physics_hash(&s->scene, scene_hash);
    int32_t fmt = TB_OUTPUT_FORMAT;
    tb_h5w_attr(w, fid, "tumbler_output_format", H5T_STD_I32LE, H5T_NATIVE_INT32, 0, &fmt);
    tb_h5w_attr_f64(w, fid, "dt", s->dt);
    tb_h5w_attr_f64(w, fid, "omega", s->scene.omega);
    tb_h5w_attr_str(w, fid, "scene_hash", scene_hash);
    tb_h5w_attr_str(w, fid, "units", "MD units: length = the diameter unit, mass m = d^3, time "
                                     "and energy as in MODEL.md");
    /* what a reader that fails on the chunks needs to know (HDF5's own
     * messages, "can't open directory", "unable to print data", do not
     * say); the same text whatever the filter, so that the content
     * checksums, which cover attributes, do not depend on it */
    tb_h5w_attr_str(w, fid, "compression",
                    "chunks go through HDF5 filter 32015 (zstd) unless the scene chose [output] "
                    "compression = deflate (each dataset's filter pipeline says which). A reader that "
                    "fails on them lacks tumbler's filter plugin: as root `cmake --install BUILD "
                    "--component hdf5-plugin` (sh scripts/demo does it), or HDF5_PLUGIN_PATH="
                    "BUILD/hdf5-plugins (docs/output.md)");

    tb_h5md_write_meta(w, fid);

    /* /particles/all: the box (the drum's bounding box; the origin of the
     * coordinates is on the axis at the plate z = 0) and what does not
     * change in time */
    hid_t p = tb_h5w_group(w, fid, "particles");
    hid_t all = tb_h5w_group(w, p, "all");
    hid_t box = tb_h5md_box(w, all);
    double edges[3] = {s->scene.diameter, s->scene.diameter, s->scene.length};
    hsize_t three = 3;
    tb_h5w_dataset_c(w, z, box, "edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &three, &three, edges);
    if (box >= 0) H5Gclose(box);
    tb_h5md_write_static(w, all, s);
    if (all >= 0) H5Gclose(all);
    if (p >= 0) H5Gclose(p);
    hid_t g = tb_h5w_group(w, fid, "observables");
    if (g >= 0) H5Gclose(g);
    return w->rc;
}

hid_t tb_h5md_series_group(tb_h5w *w, hid_t fid, int k)
{
    hid_t g = tb_h5w_group(w, fid, tb_series[k].group);
    tb_h5w_attr_str(w, g, "unit", tb_series[k].unit);
    tb_h5w_attr_str(w, g, "description", tb_series[k].about);
    return g;
}

int tb_h5md_axial_attrs(tb_h5w *w, hid_t g, const tb_sim *s, double slice_width, int64_t nslices)
{
    tb_h5w_attr_f64(w, g, "slice_width", slice_width);
    tb_h5w_attr_i64(w, g, "nslices", nslices);
    write_species_names(w, g, s);
    return w->rc;
}
