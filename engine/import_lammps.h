/* `tumbler import-lammps` (docs/scene.md, "Particles from LAMMPS"): a
 * LAMMPS data file (atom_style sphere) or text dump (dump custom with id,
 * type, diameter or radius, positions) into a scene's [fill] particles CSV,
 * types mapped to the scene's species, with a report of the particles that
 * overlap the drum's curved wall or end plates. The CSV written is read
 * back the way `tumbler init` reads it before the command succeeds. */
#ifndef TB_IMPORT_LAMMPS_H
#define TB_IMPORT_LAMMPS_H

/* The command: argv after "import-lammps". Returns the exit status (0, 1
 * usage, 2 bad input, 3 I/O). */
int tb_cli_import_lammps(int argc, char **argv);

#endif
