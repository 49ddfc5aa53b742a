/* Velocity Verlet for translation and rotation, one step at a time.
 * [choice] The forces of step n+1 are evaluated with the half-step
 * velocities v(t + dt/2), omega(t + dt/2), as LAMMPS does. */
#ifndef TB_VERLET_H
#define TB_VERLET_H

#include "sim.h"

/* Largest overlap (fraction of d_ij) the engine accepts before it calls the
 * state a numerical blow-up: beyond it two centres nearly coincide and the
 * contact normal loses its meaning. The model's soft k_n legitimately gives
 * large overlaps where a collapsing lattice hits the wall (run C's start
 * reaches about 0.6 there), so the guard sits well above those. */
#define TB_BLOWUP_OVERLAP 0.9

/* Prepares the derived structures at the start of an invocation: cell grid,
 * neighbour list (histories carried from s->pairs), contact diameters. */
int tb_verlet_prepare(tb_sim *s, tb_error *err);

/* Evaluates the forces at the current state (used once, at creation). */
void tb_verlet_initial_forces(tb_sim *s);

/* One step; fails with TB_EBLOWUP (and the step, particle and quantity in
 * err) on NaN/Inf, a runaway overlap or a particle leaving the drum. */
int tb_verlet_step(tb_sim *s, tb_error *err);

/* Diameter scale of the settling growth at a step (1 after it). */
double tb_growth_scale(const tb_sim *s, int64_t step);

#endif
