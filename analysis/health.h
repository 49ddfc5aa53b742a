/* health (health.c): whether the run can be trusted, from the scalars it
 * records at every revolution end (docs/output.md): the energy residual,
 * the largest overlap and the contact counts, as a table, a plot and a
 * verdict against the engine's guards (engine/physics/guard_limits.h). */
#ifndef AN_HEALTH_H
#define AN_HEALTH_H

/* The limits the verdict reads against: the engine's guards themselves
 * (engine/physics/guard_limits.h, a header with no dependencies). */
#include "guard_limits.h"
#define AN_GUARD_RESIDUAL TB_GUARD_RESIDUAL  /* |residual| over 1000 steps */
#define AN_GUARD_OVERLAP TB_BLOWUP_OVERLAP   /* overlap / d_ij */
/* The stress matrix's bound on a stable run's residual (docs/accuracy.md):
 * above it the residual is "large" though the guard has not tripped. */
#define AN_HEALTH_RESIDUAL_OK 0.2
/* Half the blow-up guard: above it the overlap is "large" (the stable
 * stress cases stay at 0.003..0.45 d at dt = auto, docs/accuracy.md). */
#define AN_HEALTH_OVERLAP_OK (0.5 * AN_GUARD_OVERLAP)

int an_health_main(int argc, char **argv);

#endif
