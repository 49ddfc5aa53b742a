/* Velocity Verlet for translation and rotation, one step at a time.
 * [choice] The forces of step n+1 are evaluated with the half-step
 * velocities v(t + dt/2), omega(t + dt/2), as LAMMPS does. */
#ifndef TB_VERLET_H
#define TB_VERLET_H

#include "sim.h"

/* Prepares the derived structures at the start of an invocation: cell grid,
 * neighbour list (histories carried from s->pairs), contact diameters. */
int tb_verlet_prepare(tb_sim *s, tb_error *err);

/* Evaluates the forces at the current state (used once, at creation). */
void tb_verlet_initial_forces(tb_sim *s);

/* One step; fails with TB_EBLOWUP (and the step, particle and quantity in
 * err) when a runtime guard trips (guard.h): NaN/Inf, a runaway overlap, a
 * particle leaving the drum, an energy residual out of bounds. */
int tb_verlet_step(tb_sim *s, tb_error *err);

/* Diameter scale of the settling growth at a step (1 after it). */
double tb_growth_scale(const tb_sim *s, int64_t step);

#endif
