/* The limits of the runtime guards (guard.h), in a header of their own with
 * no dependencies so that the analysis' run-health verdict
 * (analysis/health.h) reads against the engine's own numbers, not a copy. */
#ifndef TB_GUARD_LIMITS_H
#define TB_GUARD_LIMITS_H

/* Largest overlap (fraction of d_ij) the engine accepts before it calls the
 * state a numerical blow-up: beyond it two centres nearly coincide and the
 * contact normal loses its meaning. The model's soft k_n legitimately gives
 * large overlaps where a collapsing lattice hits the wall (run C's start
 * reaches about 0.6 there), so the guard sits well above those. */
#define TB_BLOWUP_OVERLAP 0.9

/* The energy residual (dE - W_wall - W_growth + D) / (N m g D) is checked
 * every TB_GUARD_ENERGY_EVERY steps (at multiples of it) over the window of
 * the last TB_GUARD_WINDOW checks (1000 steps; shorter at the start of an
 * invocation) and may not exceed TB_GUARD_RESIDUAL in magnitude: energy
 * enough to lift every particle by a drum diameter, made from nothing within
 * 1000 steps. Stable runs at dt = auto stay below 0.2 (the stress
 * matrix's bound; the residual is second order in dt since issue 17's
 * energy balance); a dt beyond the stability bound trips it within a few hundred steps
 * (docs/faults.md, docs/accuracy-stress.md). */
#define TB_GUARD_ENERGY_EVERY 100
#define TB_GUARD_WINDOW 10
#define TB_GUARD_RESIDUAL 1.0

#endif
