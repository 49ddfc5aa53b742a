/* Time-step limits from the scene (stability.h).
 *
 * Every contact of the model is a linear spring-dashpot on one coordinate x
 * (the normal overlap, or the transverse history u), x'' = -omega0^2 x -
 * 2 beta x', with omega0^2 = k / m_eff and 2 beta = gamma / m_eff for the
 * inverse effective mass 1/m_eff of that coordinate:
 *
 *  - normal, pair i j:    1/m_i + 1/m_j                    (k_n, gamma_n)
 *  - normal, wall or plate: 1/m_i (the wall does not move)  (k_n, gamma_n)
 *  - transverse: the contact point slides and the spheres roll. f_t acts
 *    at -a_i n on i, so the torque -a_i n x f_t turns i at
 *    d(omega_i)/dt = -a_i (n x f_t) / I_i, and the contact point's velocity
 *    -(a_i omega_i) x n changes by (a_i^2 / I_i) f_t for f_t normal to n.
 *    With I = m d^2 / 10 (a solid sphere), a^2 / I = 2.5 / m, so
 *    1/m_eff = 3.5 (1/m_i + 1/m_j) for a pair (7/m for equal spheres:
 *    omega_t = sqrt(7 k_g / m), MODEL.md) and 3.5 / m_i for a wall.
 *    (k_g, gamma_s^{c_i c_j}); without friction (mu = 0) Eq. 2 is capped
 *    to zero and there is no transverse mode. The caps only soften it.
 *
 * Velocity Verlet evaluates the damping at one of two velocities ([run]
 * damping_velocity, docs/scene.md); the spring always sees x at the step.
 *  - half: the half-step velocity. With u = v(t - dt/2), one step is
 *        u' = (1 - 2 beta dt) u - dt omega0^2 x,    x' = x + dt u',
 *    a linear map of trace 2 - dt^2 omega0^2 - 2 beta dt and determinant
 *    1 - 2 beta dt. Both eigenvalues lie in the unit disc iff |det| <= 1
 *    and |trace| <= 1 + det, that is iff dt^2 omega0^2 + 4 beta dt <= 4:
 *        dt <= 2 / (beta + sqrt(beta^2 + omega0^2)).
 *  - predicted: the full-step velocity predicted from the last forces,
 *    v(t + dt/2) + (dt/2) a(t). The state is (x, v, a); with y = beta dt,
 *    h = omega0 dt the map's characteristic polynomial is
 *        l^3 + (3y + h^2 - 2) l^2 + (1 - 4y) l + y.
 *    Jury's conditions: P(1) = h^2 > 0; -P(-1) = 4 - 8y - h^2 > 0; |y| < 1;
 *    1 - y^2 > |3y^2 + y h^2 + 2y - 1|. Where the second holds with
 *    equality, y < 1/2 and the last two hold strictly, so the second binds:
 *        dt <= 2 / (2 beta + sqrt(4 beta^2 + omega0^2)),
 *    the half-step bound with the damping doubled.
 * Both are 2/omega0 undamped and fall as the damping grows (to 1/beta and
 * 1/(2 beta) overdamped).
 *
 * Several contacts: for a particle held by z contacts the stiffness and
 * the damping matrices (scaled by the masses) share the contacts' geometry,
 * so each collective mode has omega^2 = k lambda and 2 beta = gamma lambda
 * for one eigenvalue lambda of that geometric matrix; by Gershgorin's
 * theorem lambda <= z / m_eff,min (each of the particle's rows sums at most
 * z terms of 1/m_i + 1/sqrt(m_i m_j) <= 2/m_min). The bound for z contacts
 * is then the one-contact bound with omega0^2 and beta scaled by z,
 * sqrt(z) times smaller undamped, z times smaller overdamped. */
#include "stability.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

double tb_stability_mode_bound(double omega0, double beta, int predicted)
{
    if (omega0 <= 0.0 && beta <= 0.0) return INFINITY;
    double b = predicted ? 2.0 * beta : beta;
    return 2.0 / (b + sqrt(b * b + omega0 * omega0));
}

/* A mode of stiffness k and damping gamma on a coordinate of effective mass
 * m_eff: kept as the binding normal or transverse mode when its
 * multi-contact bound is the smallest of its kind, and as st->one when its
 * one-contact bound is the smallest of all (damping weighs differently in
 * the two, so they may be different modes). */
static void consider(tb_stability *st, int transverse, double k, double gamma, double m_eff,
                     int predicted, const char *what)
{
    if (k <= 0.0 && gamma <= 0.0) return;
    const double z = TB_STABILITY_COORDINATION;
    tb_mode m;
    m.m_eff = m_eff;
    m.omega0 = sqrt(k / m_eff);
    m.beta = gamma / (2.0 * m_eff);
    m.bound = tb_stability_mode_bound(m.omega0, m.beta, predicted);
    m.bound_z = tb_stability_mode_bound(sqrt(z) * m.omega0, z * m.beta, predicted);
    m.transverse = transverse;
    snprintf(m.what, sizeof m.what, "%s", what);
    tb_mode *best = transverse ? &st->transverse : &st->normal;
    if (m.bound_z < best->bound_z) *best = m;
    if (m.bound < st->one.bound) st->one = m;
}

/* The collision time of a contact of effective mass m_eff (Eq. 1 alone). */
static double contact_time(const tb_scene *sc, double m_eff, int *overdamped)
{
    double beta = sc->gamma_n / (2.0 * m_eff);
    double radicand = sc->kn / m_eff - beta * beta;
    *overdamped = radicand <= 0.0;
    if (*overdamped) return M_PI * sqrt(m_eff / sc->kn);
    return M_PI / sqrt(radicand);
}

void tb_stability_compute(const tb_scene *sc, const double dmin[TB_MAX_SPECIES], int pairs,
                          tb_stability *st)
{
    memset(st, 0, sizeof *st);
    st->pairs = pairs;
    tb_mode none = {0.0, 0.0, 0.0, INFINITY, INFINITY, 0, "none"};
    st->normal = none;
    st->transverse = none;
    st->one = none;
    int pred = sc->damping_predicted;
    double m_pair = INFINITY, m_wall = INFINITY;
    char what[2 * TB_NAME_MAX + 16];   /* "pair NAME-NAME" with the longest names */
    for (int a = 0; a < sc->nspecies; a++) {
        if (dmin[a] <= 0.0) continue;
        double ma = dmin[a] * dmin[a] * dmin[a];
        const char *na = sc->species[a].name;
        m_wall = fmin(m_wall, ma);
        snprintf(what, sizeof what, "wall %s", na);
        consider(st, 0, sc->kn, sc->gamma_n, ma, pred, what);
        int rough_wall = sc->wall_rough || sc->end_plates_rough;
        /* Eq. 2 is capped by mu |f_n|: no friction, no transverse mode */
        if (rough_wall && sc->mu_pair[a][a] > 0.0) {
            snprintf(what, sizeof what, "%s %s",
                     sc->wall_rough ? "curved wall" : "end plate", na);
            consider(st, 1, sc->kg, sc->gamma_s_pair[a][a], ma / 3.5, pred, what);
        }
        if (!pairs) continue;
        for (int b = a; b < sc->nspecies; b++) {
            if (dmin[b] <= 0.0) continue;
            double mb = dmin[b] * dmin[b] * dmin[b];
            /* like species: m/2 exactly (the same bits as m_a m_b / (m_a + m_b) would not be) */
            double m_eff = a == b ? 0.5 * ma : ma * mb / (ma + mb);
            m_pair = fmin(m_pair, m_eff);
            snprintf(what, sizeof what, "pair %s-%s", na, sc->species[b].name);
            consider(st, 0, sc->kn, sc->gamma_n, m_eff, pred, what);
            if (sc->mu_pair[a][b] > 0.0) {
                snprintf(what, sizeof what, "pair %s-%s", na, sc->species[b].name);
                consider(st, 1, sc->kg, sc->gamma_s_pair[a][b], m_eff / 3.5, pred, what);
            }
        }
    }
    int od_wall = 0, od_pair = 0;
    st->t_c_wall = isfinite(m_wall) ? contact_time(sc, m_wall, &od_wall) : INFINITY;
    st->t_c = isfinite(m_pair) ? contact_time(sc, m_pair, &od_pair) : st->t_c_wall;
    st->overdamped = isfinite(m_pair) ? od_pair : od_wall;

    st->bound = st->one.bound;
    st->bound_z = fmin(st->normal.bound_z, st->transverse.bound_z);
    st->safety = st->bound / st->bound_z;
    st->accuracy = st->t_c / TB_ACCURACY_TC_FRACTION;
    st->auto_dt = fmin(st->accuracy, st->bound_z);
}

void tb_stability_from_scene(const tb_scene *sc, tb_stability *st)
{
    double dmin[TB_MAX_SPECIES] = {0};
    for (int a = 0; a < sc->nspecies; a++)
        dmin[a] = sc->species[a].diameter - sc->species[a].spread;
    tb_stability_compute(sc, dmin, 1, st);
}
