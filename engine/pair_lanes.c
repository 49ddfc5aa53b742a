#include "pair_lanes.h"

#include <math.h>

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

/* Caps (x, y, z) at magnitude cap: tb_cap of contact.h, branch-free. */
#define CAP(x, y, z, cap)                                  \
    do {                                                   \
        double t2_ = x * x + y * y + z * z;                \
        double s_ = cap / sqrt(t2_);                       \
        int over_ = t2_ > cap * cap;                       \
        double xs_ = x * s_, ys_ = y * s_, zs_ = z * s_;   \
        x = over_ ? xs_ : x;                               \
        y = over_ ? ys_ : y;                               \
        z = over_ ? zs_ : z;                               \
    } while (0)

/* tb_contact_eval of contact.h, transverse and history on, lane by lane:
 * the same operations in the same order (so the same bits); selects where
 * the scalar code branches. Compiled for the widest vectors the CPU has. */
__attribute__((target_clones("avx512f", "avx2", "default")))
static void lane_kernel(lanes *restrict L, double kn, double gamma_n, double kg,
                        double reset2, double dt)
{
    for (int l = 0; l < TB_LANES; l++) {
        double rx = L->rx[l], ry = L->ry[l], rz = L->rz[l];
        double r2 = rx * rx + ry * ry + rz * rz;
        double rij = sqrt(r2);
        double inv = 1.0 / rij;
        double nx = rx * inv, ny = ry * inv, nz = rz * inv;
        double dij = L->dij[l];
        double delta = dij - rij;
        double vdx = L->vdx[l], vdy = L->vdy[l], vdz = L->vdz[l];
        double vn = nx * vdx + ny * vdy + nz * vdz;
        /* w = v - spin x n */
        double sx = L->sx[l], sy = L->sy[l], sz = L->sz[l];
        double wx = L->vx[l] - (sy * nz - sz * ny);
        double wy = L->vy[l] - (sz * nx - sx * nz);
        double wz = L->vz[l] - (sx * ny - sy * nx);
        double sdx = L->sdx[l], sdy = L->sdy[l], sdz = L->sdz[l];
        double wdx = vdx - (sdy * nz - sdz * ny);
        double wdy = vdy - (sdz * nx - sdx * nz);
        double wdz = vdz - (sdx * ny - sdy * nx);

        double fn = kn * delta - gamma_n * vn;
        double fx = nx * fn, fy = ny * fn, fz = nz * fn;
        double diss = gamma_n * vn * vn * dt;

        double wn = wx * nx + wy * ny + wz * nz;
        double vsx = wx - nx * wn, vsy = wy - ny * wn, vsz = wz - nz * wn;
        double wdn = wdx * nx + wdy * ny + wdz * nz;
        double vsdx = wdx - nx * wdn, vsdy = wdy - ny * wdn, vsdz = wdz - nz * wdn;
        double cap = L->mu[l] * fabs(fn);
        double ngs = -L->gs[l];
        double fdx = vsdx * ngs, fdy = vsdy * ngs, fdz = vsdz * ngs;
        CAP(fdx, fdy, fdz, cap);
        diss -= (fdx * vsdx + fdy * vsdy + fdz * vsdz) * dt;

        double ux = L->ux[l] + vsx * dt, uy = L->uy[l] + vsy * dt, uz = L->uz[l] + vsz * dt;
        double uu = ux * ux + uy * uy + uz * uz;
        int reset = uu > reset2;
        double diss_reset = diss + 0.5 * kg * uu;
        diss = reset ? diss_reset : diss;
        ux = reset ? 0.0 : ux;
        uy = reset ? 0.0 : uy;
        uz = reset ? 0.0 : uz;
        L->ux[l] = ux; L->uy[l] = uy; L->uz[l] = uz;
        double kux = ux * kg, kuy = uy * kg, kuz = uz * kg;
        double fsx = kux * -1.0, fsy = kuy * -1.0, fsz = kuz * -1.0;
        CAP(fsx, fsy, fsz, cap);
        diss -= ((fsx + kux) * vsx + (fsy + kuy) * vsy + (fsz + kuz) * vsz) * dt;
        double ftx = fdx + fsx, fty = fdy + fsy, ftz = fdz + fsz;
        L->fx[l] = fx + ftx; L->fy[l] = fy + fty; L->fz[l] = fz + ftz;
        L->tx[l] = ny * ftz - nz * fty;
        L->ty[l] = nz * ftx - nx * ftz;
        L->tz[l] = nx * fty - ny * ftx;
        L->diss[l] = diss;
        L->overlap[l] = delta / dij;
    }
}

/* Loads pair k into lane l: the differences and sums computed exactly as
 * forces.c's pair_force does. */
static inline void load_lane(const tb_sim *s, lanes *L, int l, int64_t k, int predicted)
{
    const tb_pairlist *pl = &s->pairs;
    int32_t i = pl->i[k], j = pl->j[k];
    tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
    L->rx[l] = r.x; L->ry[l] = r.y; L->rz[l] = r.z;
    L->dij[l] = 0.5 * (s->dcontact[i] + s->dcontact[j]);
    tb_vec3 v = v3_sub(s->vel[i], s->vel[j]);
    L->vx[l] = v.x; L->vy[l] = v.y; L->vz[l] = v.z;
    double ai = 0.5 * s->dcontact[i], aj = 0.5 * s->dcontact[j];
    tb_vec3 spin = v3_add(v3_scale(s->omega[i], ai), v3_scale(s->omega[j], aj));
    L->sx[l] = spin.x; L->sy[l] = spin.y; L->sz[l] = spin.z;
    if (predicted) {
        tb_vec3 vd = v3_sub(s->vel_damp[i], s->vel_damp[j]);
        tb_vec3 sd = v3_add(v3_scale(s->omega_damp[i], ai), v3_scale(s->omega_damp[j], aj));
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
    double half_kg = 0.5 * cp->kg;
#pragma omp for schedule(static)
    for (int64_t b = 0; b < nblocks; b++) {
        int64_t lo = b * BLOCK, hi = lo + BLOCK < m ? lo + BLOCK : m;
        int32_t touch[BLOCK];
        int nt = 0;
        /* apart or touching: the same test as pair_force; branch-free but
         * for the rare step at which a contact ends */
        for (int64_t k = lo; k < hi; k++) {
            int32_t i = pl->i[k], j = pl->j[k];
            tb_vec3 r = v3_sub(s->pos[i], s->pos[j]);
            double r2 = v3_dot(r, r);
            double dij = 0.5 * (s->dcontact[i] + s->dcontact[j]);
            int touching = r2 < dij * dij;
            touch[nt] = (int32_t)(k - lo);
            nt += touching;
            pl->contact[k] = touching ? TB_TOUCH : TB_APART;
            tb_vec3 u = pl->u[k];
            if (!touching && (u.x != 0.0 || u.y != 0.0 || u.z != 0.0)) {
                /* history resets on separation; its spring energy is lost */
                pl->out[k].diss = half_kg * v3_dot(u, u);
                pl->u[k] = v3(0.0, 0.0, 0.0);
                pl->contact[k] = TB_SEPARATED;
            }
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
