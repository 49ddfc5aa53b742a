/* `tumbler import-lammps` (docs/scene.md, "Particles from LAMMPS"): a
 * LAMMPS data file (atom_style sphere) or text dump (dump custom with id,
 * type, diameter or radius, positions) into a scene's [fill] particles CSV,
 * types mapped to the scene's species, with a report of the particles that
 * overlap the drum's curved wall or end plates. The CSV written is read
 * back the way `tumbler init` reads it before the command succeeds. */
#ifndef TB_IMPORT_LAMMPS_H
#define TB_IMPORT_LAMMPS_H

#include <stdint.h>
#include <stdio.h>

#include "error.h"
#include "scene.h"

typedef struct tb_lammps_atom {
    int64_t id, type;
    int64_t line;       /* of the file, for messages */
    double d, density;  /* density 0: not given (a dump) */
    double x[3], v[3], w[3];
    int has_v;
    int species;        /* the scene's, once mapped */
} tb_lammps_atom;

/* What a file holds, ids sorted (each once), with the reader's own state. */
typedef struct tb_lammps {
    const char *path;
    FILE *f;
    int64_t line;
    char *buf;
    int64_t most;       /* rows the file's size can hold */
    tb_lammps_atom *a;
    int64_t n, cap;
    int has_v, has_w, has_density;
    int64_t ntypes;     /* data file header (0: not given) */
    char labels[TB_MAX_SPECIES * 4][TB_NAME_MAX];   /* Atom Type Labels, by type - 1 */
    int nlabels;
    int64_t timestep;   /* dump: of the snapshot read (-1: a data file) */
    int fail;           /* what new_atom failed with */
} tb_lammps;

/* Reads a data file or (a file beginning with "ITEM:") a dump: of a dump
 * the snapshot at `timestep`, or the last one when timestep < 0. Every
 * atom's id >= 1, type >= 1, finite diameter > 0 (and density > 0 in a
 * data file), finite position, velocity and spin; n >= 1. Refuses, with
 * file and line, whatever is not so, counts the sections do not match,
 * duplicate ids, a snapshot cut short. Nothing kept on failure. */
int tb_lammps_read(const char *path, int64_t timestep, tb_lammps *out, tb_error *err);
void tb_lammps_free(tb_lammps *l);

/* The command: argv after "import-lammps". Returns the exit status (0, 1
 * usage, 2 bad input, 3 I/O). */
int tb_cli_import_lammps(int argc, char **argv);

#endif
