/* The geometry every contact law evaluation starts from, written once: for
 * a pair (MODEL.md "Pair forces") and for a boundary (MODEL.md "Container":
 * the curved wall and the end plates, partners of infinite mass), whether
 * it touches, n (from the partner to the particle), the overlap delta, and
 * the relative velocity w of the two contact points. Used by the force pass
 * (forces.c, the lane kernel pair_lanes.c, wall.c), ARKODE's rates and
 * resets (arkode.c) and the elastic energy (energy.c, wall.c). */
#ifndef TB_CONTACT_GEOMETRY_H
#define TB_CONTACT_GEOMETRY_H

#include <math.h>

#include "contact.h"
#include "scene.h"

typedef struct tb_contact_geom {
    tb_vec3 n;
    double delta;       /* overlap: d_ij - r_ij, or into the boundary */
} tb_contact_geom;

/* Pairs: r = r_i - r_j, contact distance d_ij = (d_i + d_j)/2. */
TB_INLINE double tb_pair_dij(double di, double dj) { return 0.5 * (di + dj); }
/* The gap |r|^2 - d_ij^2: negative while the pair touches, and ARKODE's
 * root function for the contact's end (continuous in the state). */
TB_INLINE double tb_pair_gap(tb_vec3 r, double dij) { return v3_dot(r, r) - dij * dij; }
TB_INLINE int tb_pair_touching(tb_vec3 r, double dij) { return tb_pair_gap(r, dij) < 0.0; }

/* n = r_ij / |r_ij|, delta = d_ij - r_ij (for a touching pair). */
TB_INLINE tb_contact_geom tb_pair_geometry(tb_vec3 r, double dij)
{
    tb_contact_geom g;
    double rij = sqrt(v3_dot(r, r));
    g.n = v3_scale(r, 1.0 / rij);
    g.delta = dij - rij;
    return g;
}

/* a_i omega_i + a_j omega_j, with a = d/2 (the contact diameters). */
TB_INLINE tb_vec3 tb_pair_spin(double ai, tb_vec3 wi, double aj, tb_vec3 wj)
{
    return v3_add(v3_scale(wi, ai), v3_scale(wj, aj));
}

/* w = v_ij - (a_i omega_i + a_j omega_j) x n: the contact point of i (at
 * -a_i n from its centre) relative to that of j (at +a_j n from its). */
TB_INLINE tb_vec3 tb_pair_contact_velocity(tb_vec3 v, tb_vec3 spin, tb_vec3 n)
{
    return v3_sub(v, v3_cross(spin, n));
}

/* The boundaries, in this order wherever they are listed (histories,
 * ARKODE's state, the energy). */
enum { TB_WALL_CURVED = 0, TB_WALL_PLATE0 = 1, TB_WALL_PLATE1 = 2, TB_NWALLS = 3 };

typedef struct tb_wall_geom {
    int touching;
    int rough;          /* Eq. 2 applies (the scene's wall / end_plates) */
    tb_contact_geom g;
    tb_vec3 vb;         /* the boundary's velocity at the contact point */
} tb_wall_geom;

/* Whether a particle at r of radius a is well clear of the curved wall,
 * known without a root (the margin keeps the exact test's answer for the
 * particles it passes): most particles are. */
TB_INLINE int tb_curved_wall_clear(const tb_scene *sc, tb_vec3 r, double a)
{
    double inner = 0.5 * sc->diameter - a;
    return (inner > 0.0) & (r.x * r.x + r.y * r.y < inner * inner * (1.0 - 1e-12));
}

/* The curved wall against a particle at r of radius a: with rho the
 * distance from the axis and rho_hat its direction, n = -rho_hat,
 * delta = rho + a - R, the contact point R rho_hat moving at
 * omega z x R rho_hat. */
TB_INLINE tb_wall_geom tb_curved_wall_geometry(const tb_scene *sc, tb_vec3 r, double a)
{
    tb_wall_geom w;
    double R = 0.5 * sc->diameter, omega = sc->omega;
    double rho2 = r.x * r.x + r.y * r.y;
    double rho = tb_curved_wall_clear(sc, r, a) ? 0.0 : sqrt(rho2);
    w.g.delta = rho + a - R;
    w.touching = rho > 0.0 && w.g.delta > 0.0;
    w.rough = sc->wall_rough;
    w.g.n = v3(0.0, 0.0, 0.0);
    w.vb = v3(0.0, 0.0, 0.0);
    if (w.touching) {
        tb_vec3 rhat = v3(r.x / rho, r.y / rho, 0.0);
        w.g.n = v3(-rhat.x, -rhat.y, 0.0);
        w.vb = v3(-omega * R * rhat.y, omega * R * rhat.x, 0.0);
    }
    return w;
}

/* The end plate at z = 0 (side 0) or z = L (side 1): n = +-z, delta = a - z
 * or z + a - L; a rough plate turns with the drum (omega z x (x, y, 0)), a
 * smooth one is still. */
TB_INLINE tb_wall_geom tb_end_plate_geometry(const tb_scene *sc, int side, tb_vec3 r, double a)
{
    tb_wall_geom w;
    double omega = sc->omega;
    w.g.delta = side == 0 ? a - r.z : r.z + a - sc->length;
    w.touching = w.g.delta > 0.0;
    w.rough = sc->end_plates_rough;
    w.g.n = v3(0.0, 0.0, side == 0 ? 1.0 : -1.0);
    w.vb = w.rough ? v3(-omega * r.y, omega * r.x, 0.0) : v3(0.0, 0.0, 0.0);
    return w;
}

/* Boundary b (TB_WALL_*) against a particle at r of radius a. */
TB_INLINE tb_wall_geom tb_wall_geometry(const tb_scene *sc, int b, tb_vec3 r, double a)
{
    return b == TB_WALL_CURVED ? tb_curved_wall_geometry(sc, r, a)
                               : tb_end_plate_geometry(sc, b == TB_WALL_PLATE0 ? 0 : 1, r, a);
}

/* Boundary b's gap with a particle at r of radius a, ARKODE's root function
 * for the contact's end: positive apart, continuous in the state (no
 * shortcut), zero where the overlaps above are: R - rho - a for the curved
 * wall, z - a and L - z - a for the plates. The plate at z = 0 gives
 * exactly -delta; for the curved wall and the plate at z = L the rounding
 * differs from delta's in the last bit (the root-found trajectories were
 * computed with these). */
TB_INLINE double tb_wall_gap(const tb_scene *sc, int b, tb_vec3 r, double a)
{
    if (b == TB_WALL_CURVED) return 0.5 * sc->diameter - sqrt(r.x * r.x + r.y * r.y) - a;
    return b == TB_WALL_PLATE0 ? r.z - a : sc->length - r.z - a;
}

/* w = v - a omega x n - v_b: the particle's contact point (at -a n from its
 * centre) relative to the boundary's. */
TB_INLINE tb_vec3 tb_wall_contact_velocity(tb_vec3 v, tb_vec3 om, double a, tb_vec3 n, tb_vec3 vb)
{
    return v3_sub(v3_sub(v, v3_scale(v3_cross(om, n), a)), vb);
}

#endif
