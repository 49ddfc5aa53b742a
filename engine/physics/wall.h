/* The container: the rotating curved wall (rough: Eq. 1 + Eq. 2 against a
 * partner of infinite mass moving at omega z x R rho_hat; smooth: Eq. 1) and
 * the end plates at z = 0 and z = L (smooth: Eq. 1 only; rough: Eq. 2 too,
 * the plates turning with the drum). */
#ifndef TB_WALL_H
#define TB_WALL_H

#include "contact.h"
#include "contact_geometry.h"
#include "sim.h"

typedef struct tb_wall_result {
    tb_vec3 f, torque;
    double diss;     /* energy dissipated this step */
    double work;     /* work done on the particle by the moving boundary */
    double overlap;  /* largest overlap / d with a boundary */
} tb_wall_result;

/* The separation reset of a boundary history u (NULL when not kept) once
 * the particle no longer touches the boundary (wg: contact_geometry.h),
 * its spring energy added to *diss: Verlet's force pass (wall.c) and
 * ARKODE's interval-end resets (arkode.c). Returns whether u was reset. */
static inline int tb_wall_separate(const tb_wall_geom *wg, tb_vec3 *u, double kg, double *diss)
{
    return !wg->touching && u ? tb_history_separate(u, kg, diss) : 0;
}

/* Particle p against a boundary it touches (wg), with the motion v, om
 * (and the damping's vd, omd; NULL: the same): the contact law, its torque,
 * dissipation, the boundary's work and the overlap added to *acc; u, p's
 * history with it (NULL when not kept), stepped when advance (a Verlet
 * step of cp->dt), read as ARKODE's state otherwise (diss and work then
 * rates). The one boundary contact of Verlet and ARKODE. */
tb_contact_result tb_boundary_contact(const tb_sim *s, const tb_contact_params *cp, int advance,
                                      int64_t p, const tb_wall_geom *wg, tb_vec3 v, tb_vec3 om,
                                      const tb_vec3 *vd, const tb_vec3 *omd, tb_vec3 *u,
                                      tb_wall_result *acc);

/* Whether tb_wall_forces can do anything for p: it is not clear of the
 * curved wall, touches a plate or holds a boundary history (to be reset
 * on separation). Zero: its result is all zeros. Branch-free, for a pass
 * that lists the few particles at the boundaries (forces.c). */
TB_INLINE int tb_wall_may_act(const tb_sim *s, int64_t p)
{
    tb_vec3 r = s->pos[p];
    double a = 0.5 * s->dcontact[p];
    uint64_t held = 0;
    if (s->wall_u) held |= tb_history_held_bits(&s->wall_u[p]);
    for (int side = 0; side < 2; side++)
        if (s->plate_u[side]) held |= tb_history_held_bits(&s->plate_u[side][p]);
    return (!tb_curved_wall_clear(&s->scene, r, a)) | tb_end_plate_geometry(&s->scene, 0, r, a).touching |
           tb_end_plate_geometry(&s->scene, 1, r, a).touching | (held != 0);
}

/* All boundary forces on particle p at the current positions and velocities;
 * updates its wall histories. */
tb_wall_result tb_wall_forces(tb_sim *s, const tb_contact_params *cp, int64_t p);

/* Elastic energy stored in p's boundary contacts. */
double tb_wall_elastic_energy(const tb_sim *s, int64_t p);

#endif
