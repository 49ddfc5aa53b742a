/* `tumbler export` (docs/output.md, "Exporting a frame"): one recorded
 * frame, or the newest checkpoint, written as the scene's fill CSV, as
 * extended XYZ (OVITO, ASE), as a LAMMPS data file (atom_style sphere)
 * with an input snippet that carries the run's dt and the scene's types,
 * and as a LAMMPS text dump; every frame into one XYZ or dump file. */
#ifndef TB_EXPORT_H
#define TB_EXPORT_H

#include <stdio.h>

#include "frames.h"
#include "scene.h"

/* The writers, all numbers %.17g (exact for the float64 and float32 they
 * come from). */
int tb_export_csv(FILE *out, const tb_frame *fr, const tb_scene *sc);
int tb_export_xyz(FILE *out, const tb_frame *fr, const tb_scene *sc);
int tb_export_lammps(FILE *out, const tb_frame *fr, const tb_scene *sc, const char *rundir);
/* one snapshot of a LAMMPS text dump */
int tb_export_dump(FILE *out, const tb_frame *fr, const tb_scene *sc);
/* the input snippet beside data file `data_name` (as read_data will be given it) */
int tb_export_lammps_input(FILE *out, const tb_frame *fr, const tb_scene *sc, const char *data_name);

/* The command: argv after "export". Returns the exit status (0, 1 usage,
 * 2 bad input, 3 I/O). */
int tb_cli_export(int argc, char **argv);

#endif
