/* The container: the rotating curved wall (rough: Eq. 1 + Eq. 2 against a
 * partner of infinite mass moving at omega z x R rho_hat; smooth: Eq. 1) and
 * the end plates at z = 0 and z = L (smooth: Eq. 1 only; rough: Eq. 2 too,
 * the plates turning with the drum). */
#ifndef TB_WALL_H
#define TB_WALL_H

#include "contact.h"
#include "sim.h"

typedef struct tb_wall_result {
    tb_vec3 f, torque;
    double diss;     /* energy dissipated this step */
    double work;     /* work done on the particle by the moving boundary */
    double overlap;  /* largest overlap / d with a boundary */
} tb_wall_result;

/* All boundary forces on particle p at the current positions and velocities;
 * updates its wall histories. */
tb_wall_result tb_wall_forces(tb_sim *s, const tb_contact_params *cp, int64_t p);

/* Elastic energy stored in p's boundary contacts. */
double tb_wall_elastic_energy(const tb_sim *s, int64_t p);

#endif
