/* The initial state: a lattice fill (MODEL.md "Initial state") or particles
 * read from a CSV file (species,d,x,y,z,vx,vy,vz,wx,wy,wz). */
#ifndef TB_FILL_H
#define TB_FILL_H

#include "sim.h"

/* Creates s (tb_sim_create) and places the particles the scene asks for.
 * Sets id (0..n-1), species, diameter, dcontact, masses, pos, vel, omega,
 * rng, grow_scale0 and grow_steps; forces and histories are zero. Refuses an
 * empty drum, a fill that cannot fit, bad CSV rows (file:line), particles
 * outside the drum and coincident particles, writing nothing. */
int tb_fill(tb_sim *s, const tb_scene *sc, tb_error *err);

/* How deep a CSV particle with its centre inside may press into the curved
 * wall or an end plate, as a fraction of its diameter: a contact, as deep as
 * a settled bed gets under its own weight (0.24 d at the wall of run A's
 * cross-section, k_n = 1000), so that any state the engine exports starts a
 * run again; the engine calls an overlap of 0.9 d a blow-up (guard_limits.h). */
#define TB_FILL_BOUNDARY_OVERLAP 0.4

#endif
