#include "pair_lanes.h"

#include <math.h>

#include "contact_geometry.h"

/* Entries per block: the list is cut into blocks whatever the threads; a
 * block's touching pairs go through the lane kernel TB_LANES at a time. */
#define BLOCK 256
#define TB_LANES 8

/* The inputs of TB_LANES contacts, one array per quantity, so that the
 * compiler can run the lanes side by side in vector registers. */
typedef struct lanes {
    double rx[TB_LANES], ry[TB_LANES], rz[TB_LANES];      /* pos_i - pos_j */
    double dij[TB_LANES];
    double vx[TB_LANES], vy[TB_LANES], vz[TB_LANES];      /* vel_i - vel_j (half step) */
    double vdx[TB_LANES], vdy[TB_LANES], vdz[TB_LANES];   /* the damping's velocity */
    double sx[TB_LANES], sy[TB_LANES], sz[TB_LANES];      /* a_i w_i + a_j w_j */
    double sdx[TB_LANES], sdy[TB_LANES], sdz[TB_LANES];   /* the same, damping's spins */
    double ux[TB_LANES], uy[TB_LANES], uz[TB_LANES];      /* history in, then out */
    double gs[TB_LANES], mu[TB_LANES];
    /* results */
    double fx[TB_LANES], fy[TB_LANES], fz[TB_LANES];
    double tx[TB_LANES], ty[TB_LANES], tz[TB_LANES];      /* n x f_t */
    double diss[TB_LANES], overlap[TB_LANES];
} lanes;

/* Lane l's vector q (one of the three-array quantities above). */
#define LANE_V3(q, l) v3(L->q##x[l], L->q##y[l], L->q##z[l])

/* The pair geometry and the contact law, transverse and history on, lane
 * by lane: the very functions the scalar path (forces.c) calls, inlined
 * into a loop over the lanes that the compiler runs side by side in vector
 * registers (they have no branches on the data). Compiled for the widest
 * vectors the CPU has. */
__attribute__((target_clones("avx512f", "avx2", "default")))
static void lane_kernel(lanes *restrict L, double kn, double gamma_n, double kg,
                        double reset2, double dt)
{
    const tb_contact_params cp = {kn, gamma_n, kg, reset2, dt};
    for (int l = 0; l < TB_LANES; l++) {
        double dij = L->dij[l];
        tb_contact_geom g = tb_pair_geometry(LANE_V3(r, l), dij);
        tb_vec3 vd = LANE_V3(vd, l);
        double vn = v3_dot(g.n, vd);
        tb_vec3 w = tb_pair_contact_velocity(LANE_V3(v, l), LANE_V3(s, l), g.n);
        tb_vec3 wd = tb_pair_contact_velocity(vd, LANE_V3(sd, l), g.n);
        tb_vec3 u = LANE_V3(u, l);
        tb_contact_result res = tb_contact_law(&cp, L->gs[l], L->mu[l], g.n, g.delta, vn, w, wd,
                                               &u, 1, 1, 1);
        L->ux[l] = u.x; L->uy[l] = u.y; L->uz[l] = u.z;
        L->fx[l] = res.f.x; L->fy[l] = res.f.y; L->fz[l] = res.f.z;
        tb_vec3 t = v3_cross(g.n, res.ft);
        L->tx[l] = t.x; L->ty[l] = t.y; L->tz[l] = t.z;
        L->diss[l] = res.diss;
        L->overlap[l] = g.delta / dij;
    }
}

/* Loads pair k into lane l: the differences and sums computed with the
 * helpers forces.c's pair_force uses. */
static inline void load_lane(const tb_sim *s, lanes *L, int l, int64_t k, int predicted)
{
    const tb_pairlist *pl = &s->pairs;
    int32_t i = pl->i[k], j = pl->j[k];
    tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
    L->rx[l] = r.x; L->ry[l] = r.y; L->rz[l] = r.z;
    L->dij[l] = tb_pair_dij(s->dcontact[i], s->dcontact[j]);
    tb_vec3 v = v3_sub(s->vel[i], s->vel[j]);
    L->vx[l] = v.x; L->vy[l] = v.y; L->vz[l] = v.z;
    double ai = 0.5 * s->dcontact[i], aj = 0.5 * s->dcontact[j];
    tb_vec3 spin = tb_pair_spin(ai, s->omega[i], aj, s->omega[j]);
    L->sx[l] = spin.x; L->sy[l] = spin.y; L->sz[l] = spin.z;
    if (predicted) {
        tb_vec3 vd = v3_sub(s->vel_damp[i], s->vel_damp[j]);
        tb_vec3 sd = tb_pair_spin(ai, s->omega_damp[i], aj, s->omega_damp[j]);
        L->vdx[l] = vd.x; L->vdy[l] = vd.y; L->vdz[l] = vd.z;
        L->sdx[l] = sd.x; L->sdy[l] = sd.y; L->sdz[l] = sd.z;
    } else {
        L->vdx[l] = v.x; L->vdy[l] = v.y; L->vdz[l] = v.z;
        L->sdx[l] = spin.x; L->sdy[l] = spin.y; L->sdz[l] = spin.z;
    }
    tb_vec3 u = pl->u[k];
    L->ux[l] = u.x; L->uy[l] = u.y; L->uz[l] = u.z;
    int ci = s->species[i], cj = s->species[j];
    L->gs[l] = s->scene.gamma_s_pair[ci][cj];
    L->mu[l] = s->scene.mu_pair[ci][cj];
}

/* An unused lane: a harmless contact (finite, not at zero distance) whose
 * results are dropped. */
static inline void pad_lane(lanes *L, int l)
{
    L->rx[l] = 1.0; L->ry[l] = 0.0; L->rz[l] = 0.0;
    L->dij[l] = 1.5;
    L->vx[l] = L->vy[l] = L->vz[l] = 0.0;
    L->vdx[l] = L->vdy[l] = L->vdz[l] = 0.0;
    L->sx[l] = L->sy[l] = L->sz[l] = 0.0;
    L->sdx[l] = L->sdy[l] = L->sdz[l] = 0.0;
    L->ux[l] = L->uy[l] = L->uz[l] = 0.0;
    L->gs[l] = L->mu[l] = 0.0;
}

static inline void store_lane(tb_pairlist *pl, const lanes *L, int l, int64_t k)
{
    pl->u[k] = v3(L->ux[l], L->uy[l], L->uz[l]);
    tb_pair_out *o = &pl->out[k];
    o->f = v3(L->fx[l], L->fy[l], L->fz[l]);
    o->nxft = v3(L->tx[l], L->ty[l], L->tz[l]);
    o->diss = L->diss[l];
    o->overlap = L->overlap[l];
    pl->contact[k] = TB_TOUCH;
}

/* Called inside the force pass's parallel region. */
void tb_pair_lanes_pass(tb_sim *s, const tb_contact_params *cp)
{
    tb_pairlist *pl = &s->pairs;
    int64_t m = pl->n, nblocks = (m + BLOCK - 1) / BLOCK;
    int predicted = s->vel_damp != NULL;
#pragma omp for schedule(static)
    for (int64_t b = 0; b < nblocks; b++) {
        int64_t lo = b * BLOCK, hi = lo + BLOCK < m ? lo + BLOCK : m;
        int32_t touch[BLOCK];
        int nt = 0;
        /* apart or touching: the same test as pair_force; branch-free but
         * for the rare step at which a contact ends */
        for (int64_t k = lo; k < hi; k++) {
            int32_t i = pl->i[k], j = pl->j[k];
            int touching = tb_pair_touching(v3_sub(s->pos[i], s->pos[j]),
                                            tb_pair_dij(s->dcontact[i], s->dcontact[j]));
            touch[nt] = (int32_t)(k - lo);
            nt += touching;
            pl->contact[k] = touching ? TB_TOUCH : TB_APART;
            if (!touching && tb_history_held(pl->u[k])) tb_pair_separate(pl, k, cp->kg);
        }
        lanes L;
        for (int t0 = 0; t0 < nt; t0 += TB_LANES) {
            int nl = nt - t0 < TB_LANES ? nt - t0 : TB_LANES;
            for (int l = 0; l < nl; l++) load_lane(s, &L, l, lo + touch[t0 + l], predicted);
            for (int l = nl; l < TB_LANES; l++) pad_lane(&L, l);
            lane_kernel(&L, cp->kn, cp->gamma_n, cp->kg, cp->reset2, cp->dt);
            for (int l = 0; l < nl; l++) store_lane(pl, &L, l, lo + touch[t0 + l]);
        }
    }
}
