/* Time-step limits of a scene: the collision time t_c, the velocity-Verlet
 * stability bound of the stiffest contact mode (normal spring, transverse
 * spring with rotation, damping included, walls included), the bound for a
 * particle held by several contacts, and the accuracy bound. `dt = auto` is
 * chosen from them (docs/scene.md "dt = auto"; the derivation is in
 * stability.c). */
#ifndef TB_STABILITY_H
#define TB_STABILITY_H

#include "scene.h"

/* The accuracy bound is t_c / TB_ACCURACY_TC_FRACTION. The accuracy study
 * (docs/accuracy.md) decides this number; it is the one place it lives. */
#define TB_ACCURACY_TC_FRACTION 30.0

/* [choice] The multi-contact safety: the bound for a particle of the
 * smallest size held by this many contacts at once (12: the most equal
 * spheres that can touch one, and a smallest particle has no smaller
 * partners). */
#define TB_STABILITY_COORDINATION 12.0

/* One contact mode: x'' = -omega0^2 x - 2 beta x'. */
typedef struct tb_mode {
    double m_eff;    /* effective mass of the contact (translation only) */
    double omega0;   /* undamped angular frequency */
    double beta;     /* damping rate */
    double bound;    /* velocity-Verlet stability bound for one contact */
    double bound_z;  /* the same with TB_STABILITY_COORDINATION contacts */
    int transverse;  /* 0: normal mode, 1: transverse */
    char what[2 * TB_NAME_MAX + 16];   /* the contact: "pair s-s", "wall s", "curved wall s", "end plate s" */
} tb_mode;

typedef struct tb_stability {
    int pairs;           /* 0: one particle, no pair contacts (the wall's modes only) */
    double t_c;          /* collision time of the lightest pair (the wall's if there is no pair) */
    double t_c_wall;     /* collision time of the lightest particle with a wall */
    int overdamped;      /* the lightest contact does not oscillate: t_c is pi sqrt(m_eff/k_n) */
    tb_mode normal;      /* the binding normal mode (smallest bound_z) */
    tb_mode transverse;  /* the binding transverse mode; bound = INFINITY if none */
    tb_mode one;         /* the mode of smallest one-contact bound */
    double bound;        /* stability bound for one contact (one.bound): beyond it a pair diverges */
    double bound_z;      /* for a particle held by TB_STABILITY_COORDINATION contacts */
    double safety;       /* bound / bound_z */
    double accuracy;     /* t_c / TB_ACCURACY_TC_FRACTION */
    double auto_dt;      /* min(accuracy, bound_z): what dt = auto gives */
} tb_stability;

/* Limits for the smallest particle of each species: dmin[c] is the smallest
 * diameter of species c, or <= 0 when the species has no particle.
 * pairs: 0 when no two particles exist (a single particle). */
void tb_stability_compute(const tb_scene *sc, const double dmin[TB_MAX_SPECIES], int pairs,
                          tb_stability *st);

/* Limits from the scene alone: diameters down to d_c - spread. */
void tb_stability_from_scene(const tb_scene *sc, tb_stability *st);

/* Velocity-Verlet bound of one damped mode, the damping evaluated at the
 * half-step velocity (predicted = 0: stable iff dt^2 omega0^2 + 4 beta dt
 * <= 4) or at the full-step one predicted from the last forces (predicted =
 * 1: dt^2 omega0^2 + 8 beta dt <= 4). Derivations in stability.c. */
double tb_stability_mode_bound(double omega0, double beta, int predicted);

#endif
