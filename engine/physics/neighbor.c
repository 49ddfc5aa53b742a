#include "neighbor.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "contact.h"
#include "pairlist.h"

/* Partners a particle's scan may find before the build grows its scratch
 * (doubling it and scanning again). A small sphere finds about 12 (half
 * its neighbours within d_ij + skin, and the big ones). */
#define TB_NB_STRIDE 48   /* 47 partners and the scan's spare slot */
#define TB_NB_INLINE static inline __attribute__((always_inline))

/* ---- size classes ------------------------------------------------------ */

/* Cells of d_max + skin make a small particle scan ~27 big cells for
 * partners mostly small. With two classes (the big species in a grid of
 * their own) a small particle scans small cells for the small and medium
 * ones and big cells for the few big ones. Run A settled, list build, 1
 * thread CPU (bench/kernel): 680 ns/particle with one grid, 550 with the
 * branch-free scan below, 475 with both; cells of half the small edge (5^3
 * of them) took fewer instructions but 565 ns (more, shorter rows). */

/* A particle scans reach cells on each side of its own in a grid, enough
 * for its largest cut against the grid's class (|x_j - x_i| < cut spans at
 * most ceil(cut / edge) cells). */
static int grid_reach(double d_scanner, double d_grid_max, double skin, double edge)
{
    return (int)ceil((0.5 * (d_scanner + d_grid_max) + skin) / edge);
}

/* Candidates a build scans with the classes split at `split` (every
 * particle of diameter <= split in grid 0), in units of the bed's number
 * density: each particle scans (2 reach + 1)^3 cells of each grid, a cell
 * holding edge^3 times that grid's share of the particles; a cell visit
 * costs about half a candidate test. split >= dmax: one grid. */
static double scan_cost(const double *d, int64_t n, double split, double dmax, double skin,
                        double *dsmall_out)
{
    double dsmall = 0.0;
    int64_t nbig = 0;
    for (int64_t p = 0; p < n; p++) {
        if (d[p] > split) nbig++;
        else dsmall = fmax(dsmall, d[p]);
    }
    *dsmall_out = dsmall;
    double fbig = (double)nbig / (double)n, fsmall = 1.0 - fbig;
    double eb = dmax + skin, es = dsmall + skin;
    if (nbig == 0 || nbig == n) return 27.0 * (eb * eb * eb + 0.5);
    double cost = 0.0;
    for (int c = 0; c < 2; c++) {          /* the scanning particle's class */
        double dc = c ? dmax : dsmall, share = c ? fbig : fsmall;
        int rs = grid_reach(dc, dsmall, skin, es), rb = grid_reach(dc, dmax, skin, eb);
        double cs = (2.0 * rs + 1) * (2.0 * rs + 1) * (2.0 * rs + 1);
        double cb = (2.0 * rb + 1) * (2.0 * rb + 1) * (2.0 * rb + 1);
        cost += share * (cs * (es * es * es * fsmall + 0.5) + cb * (eb * eb * eb * fbig + 0.5));
    }
    return cost;
}

/* The split between the size classes that makes the scan cheapest, among
 * the species' largest diameters (a CSV fill's species too); dmax (one
 * grid) unless a split saves at least a fifth of the candidates. */
static double choose_split(const tb_sim *s, double skin)
{
    double dmax_sp[TB_MAX_SPECIES] = {0};
    for (int64_t p = 0; p < s->n; p++)
        dmax_sp[s->species[p]] = fmax(dmax_sp[s->species[p]], s->diameter[p]);
    double dsmall, best = s->dmax, one = scan_cost(s->diameter, s->n, s->dmax, s->dmax, skin, &dsmall);
    double best_cost = one;
    for (int c = 0; c < s->scene.nspecies; c++) {
        double split = dmax_sp[c];
        if (!(split > 0.0) || split >= s->dmax) continue;
        double cost = scan_cost(s->diameter, s->n, split, s->dmax, skin, &dsmall);
        if (cost < best_cost) { best_cost = cost; best = split; }
    }
    return best_cost < 0.8 * one ? best : s->dmax;
}

/* Grid g of cells of the given edge over the drum's bounding box; refused
 * beyond TB_MAX_CELLS cells (a drum huge against its particles). */
static int grid_setup(tb_sim *s, tb_cell_grid *g, double edge, tb_error *err)
{
    const tb_scene *sc = &s->scene;
    double R = 0.5 * sc->diameter;
    double lo[3] = {-R - edge, -R - edge, -edge};
    double hi[3] = {R + edge, R + edge, sc->length + edge};
    /* counted in double and range-checked before any cast: a drum huge
     * against its particles (or a NaN size) is refused, not wrapped */
    double cells = 1.0, along[3];
    for (int a = 0; a < 3; a++) {
        along[a] = fmax(1.0, floor((hi[a] - lo[a]) / edge));
        cells *= along[a];
    }
    if (!(cells <= (double)TB_MAX_CELLS))
        return tb_fail(err, TB_EINVAL, "%s: [drum] diameter %.6g, length %.6g: with particles of at "
                       "most %.6g the neighbour grid would have %.3g cells, more than %lld (2^28)",
                       sc->path, sc->diameter, sc->length, s->dmax, cells, (long long)TB_MAX_CELLS);
    int64_t total = 1;
    g->size = edge;
    for (int a = 0; a < 3; a++) {
        g->origin[a] = lo[a];
        g->n[a] = (int)along[a];
        total *= g->n[a];
    }
    free(g->start); free(g->items); free(g->xyzd);
    g->start = calloc((size_t)total + 1, sizeof *g->start);
    g->items = calloc((size_t)s->n + 1, sizeof *g->items);
    g->xyzd = malloc(((size_t)s->n + 1) * 4 * sizeof *g->xyzd);
    if (!g->start || !g->items || !g->xyzd)
        return tb_fail(err, TB_ENOMEM, "out of memory for %lld cells", (long long)total);
    return TB_OK;
}

int tb_neighbor_init(tb_sim *s, double skin, tb_error *err)
{
    s->skin = skin;
    s->class_split = s->n > 0 ? choose_split(s, skin) : s->dmax;
    s->ngrids = s->class_split < s->dmax ? 2 : 1;
    double dsmall = 0.0;
    for (int64_t p = 0; p < s->n; p++)
        if (s->diameter[p] <= s->class_split) dsmall = fmax(dsmall, s->diameter[p]);
    double dgrid[2] = {s->ngrids == 2 ? dsmall : s->dmax, s->dmax};
    for (int g = 0; g < s->ngrids; g++) {
        int rc = grid_setup(s, &s->grid[g], dgrid[g] + skin, err);
        if (rc == TB_EINVAL && g == 0 && s->ngrids == 2) {
            /* the small cells would be too many: one grid of big cells */
            s->ngrids = 1;
            s->class_split = dgrid[0] = s->dmax;
            rc = grid_setup(s, &s->grid[0], s->dmax + skin, err);
        }
        if (rc) return rc;
    }
    for (int g = 0; g < s->ngrids; g++)
        for (int c = 0; c < s->ngrids; c++)
            s->grid[g].reach[c] = grid_reach(dgrid[c], dgrid[g], skin, s->grid[g].size);

    free(s->pair_count); free(s->nb_scratch); free(s->nb_qpos); free(s->nb_found); free(s->nb_fill);
    s->nb_stride = TB_NB_STRIDE;
    s->nb_scratch = malloc(((size_t)s->n + 1) * TB_NB_STRIDE * sizeof *s->nb_scratch);
    s->pair_count = calloc((size_t)s->n + 1, sizeof *s->pair_count);
    s->nb_qpos = calloc((size_t)s->n + 1, sizeof *s->nb_qpos);
    s->nb_found = calloc((size_t)s->n + 1, sizeof *s->nb_found);
    s->nb_fill = calloc((size_t)s->n + 1, sizeof *s->nb_fill);
    if (!s->pair_count || !s->nb_scratch || !s->nb_qpos || !s->nb_found || !s->nb_fill)
        return tb_fail(err, TB_ENOMEM, "out of memory for the neighbour scan of %lld particles",
                       (long long)s->n);
    return TB_OK;
}

static inline int class_of(const tb_sim *s, int64_t p) { return s->diameter[p] > s->class_split; }

/* A particle outside the grid (it has left the drum) is clamped into the
 * edge cells: it still finds its neighbours there, and the blow-up check
 * reports it. */
static int cell_coord(const tb_cell_grid *g, double x, int a)
{
    /* clamped in double, before the cast: a particle far outside (or NaN)
     * must not overflow the conversion */
    double c = floor((x - g->origin[a]) / g->size);
    if (!(c >= 0.0)) return 0;  /* also NaN */
    if (c >= (double)g->n[a]) return g->n[a] - 1;
    return (int)c;
}

static int32_t cell_index(const tb_cell_grid *g, tb_vec3 r)
{
    int cx = cell_coord(g, r.x, 0), cy = cell_coord(g, r.y, 1), cz = cell_coord(g, r.z, 2);
    return (int32_t)(((int64_t)cz * g->n[1] + cy) * g->n[0] + cx);
}

/* Counting sort of the particles of grid gi's class into its cells, each
 * cell in index order; their coordinates and diameters copied beside, in
 * that order, for the scan; each particle's place there in nb_qpos.
 * cell_of: per-particle scratch. */
static void bin_particles(tb_sim *s, int gi, int32_t *cell_of)
{
    tb_cell_grid *g = &s->grid[gi];
    int64_t ncells = (int64_t)g->n[0] * g->n[1] * g->n[2];
    int all = s->ngrids == 1;
    memset(g->start, 0, (size_t)(ncells + 1) * sizeof *g->start);
#pragma omp parallel for schedule(static) if (s->n > TB_PARALLEL_MIN)
    for (int64_t p = 0; p < s->n; p++)
        cell_of[p] = all || class_of(s, p) == gi ? cell_index(g, s->pos[p]) : -1;
    for (int64_t p = 0; p < s->n; p++)
        if (cell_of[p] >= 0) g->start[cell_of[p] + 1]++;
    for (int64_t c = 0; c < ncells; c++) g->start[c + 1] += g->start[c];
    int32_t *fillp = g->start;  /* reuse: shift back afterwards */
    for (int64_t p = 0; p < s->n; p++)
        if (cell_of[p] >= 0) {
            s->nb_qpos[p] = fillp[cell_of[p]];
            g->items[fillp[cell_of[p]]++] = (int32_t)p;
        }
    for (int64_t c = ncells; c > 0; c--) g->start[c] = g->start[c - 1];
    g->start[0] = 0;
#pragma omp parallel for schedule(static) if (s->n > TB_PARALLEL_MIN)
    for (int64_t q = 0; q < g->start[ncells]; q++) {
        int32_t p = g->items[q];
        g->xyzd[4 * q + 0] = s->pos[p].x;
        g->xyzd[4 * q + 1] = s->pos[p].y;
        g->xyzd[4 * q + 2] = s->pos[p].z;
        g->xyzd[4 * q + 3] = s->diameter[p];
    }
}

/* The pairs particle i finds within d_ij + skin, each pair of the list
 * found once, by one of its two particles: in i's own grid only the items
 * after i's place (the stencil of cells is symmetric, so the pair of two
 * same-class particles is found by the one placed first: half the
 * candidates), in the big class's grid every item when i is small, in the
 * small class's grid none when i is big (its small partners find it).
 * The first `cap` partners (of any index) go to out, which has a spare
 * slot beyond: every candidate is written before the distance test
 * decides whether it stays, without a branch. Returns the count. Which
 * particle finds a pair changes only the order of the list's rows before
 * they are sorted: not a bit. */
TB_NB_INLINE int64_t scan_partners(const tb_sim *s, int64_t i, int32_t *out, int64_t cap)
{
    tb_vec3 ri = s->pos[i];
    double di = s->diameter[i];
    int ci = s->ngrids == 2 ? class_of(s, i) : 0;
    int64_t count = 0;
    for (int gi = ci; gi < s->ngrids; gi++) {
        const tb_cell_grid *g = &s->grid[gi];
        int32_t qmin = gi == ci ? s->nb_qpos[i] + 1 : 0;
        int nx = g->n[0], ny = g->n[1], nz = g->n[2], k = g->reach[ci];
        int cx = cell_coord(g, ri.x, 0), cy = cell_coord(g, ri.y, 1), cz = cell_coord(g, ri.z, 2);
        for (int z = cz - k > 0 ? cz - k : 0; z <= cz + k && z < nz; z++)
            for (int y = cy - k > 0 ? cy - k : 0; y <= cy + k && y < ny; y++) {
                /* the cells x - k .. x + k of one row are contiguous */
                int x0 = cx - k > 0 ? cx - k : 0, x1 = cx + k < nx - 1 ? cx + k : nx - 1;
                int32_t row = (z * ny + y) * nx;
                int32_t q0 = g->start[row + x0], q1 = g->start[row + x1 + 1];
                for (int32_t q = q0 > qmin ? q0 : qmin; q < q1; q++) {
                    const double *c4 = g->xyzd + 4 * (int64_t)q;
                    double ddx = ri.x - c4[0], ddy = ri.y - c4[1], ddz = ri.z - c4[2];
                    double cut = 0.5 * (di + c4[3]) + s->skin;
                    out[count < cap ? count : cap] = g->items[q];
                    count += ddx * ddx + ddy * ddy + ddz * ddz < cut * cut;
                }
            }
    }
    return count;
}

static void sort_ints(int32_t *a, int64_t n)
{
    for (int64_t k = 1; k < n; k++) {
        int32_t v = a[k];
        int64_t m = k - 1;
        while (m >= 0 && a[m] > v) { a[m + 1] = a[m]; m--; }
        a[m + 1] = v;
    }
}

/* Start offsets per particle i of a list sorted by (i, j). */
static void list_starts(const tb_pairlist *pl, int64_t n, int64_t *start)
{
    for (int64_t p = 0; p <= n; p++) start[p] = 0;
    for (int64_t k = 0; k < pl->n; k++) start[pl->i[k] + 1]++;
    for (int64_t p = 0; p < n; p++) start[p + 1] += start[p];
}

int tb_neighbor_build(tb_sim *s, tb_error *err)
{
    int64_t n = s->n;
    int32_t *cell_of = s->nb_scratch;   /* free until the scan below */
    for (int g = 0; g < s->ngrids; g++) bin_particles(s, g, cell_of);

    /* the current list becomes the previous one; its histories are looked up
     * by (i, j) while the new one is filled */
    tb_pairlist tmp = s->pairs_prev;
    s->pairs_prev = s->pairs;
    s->pairs = tmp;
    tb_pairlist *old = &s->pairs_prev, *pl = &s->pairs;

    /* one scan into a scratch of a fixed stride (the partners particle p
     * found at p * stride), grown and scanned again when some particle
     * found more; then each pair counted in its row, the row of its lower
     * index, and written there (rows are sorted below, so the order in
     * which threads write them does not matter) */
    int64_t *count = s->pair_count;
    int32_t *found = s->nb_found, *fill = s->nb_fill;
    int par = n > TB_PARALLEL_MIN;
    for (;;) {
        int64_t stride = s->nb_stride, most = 0;
        int32_t *scratch = s->nb_scratch;
#pragma omp parallel for schedule(static) if (par) reduction(max : most)
        for (int64_t p = 0; p < n; p++) {
            int64_t c = scan_partners(s, p, scratch + p * stride, stride - 1);
            found[p] = (int32_t)(c < stride - 1 ? c : stride - 1);
            if (c > most) most = c;
        }
        if (most <= stride - 1) break;
        int64_t want = stride;
        while (want - 1 < most) want *= 2;
        int32_t *grown = realloc(s->nb_scratch, ((size_t)n + 1) * (size_t)want * sizeof *grown);
        if (!grown) return tb_fail(err, TB_ENOMEM, "out of memory for the neighbour scan of %lld particles", (long long)n);
        s->nb_scratch = grown;
        s->nb_stride = want;
    }
    const int64_t stride = s->nb_stride;
    const int32_t *scratch = s->nb_scratch;
    memset(count, 0, ((size_t)n + 1) * sizeof *count);
#pragma omp parallel for schedule(static) if (par)
    for (int64_t p = 0; p < n; p++)
        for (int32_t e = 0; e < found[p]; e++) {
            int32_t q = scratch[p * stride + e];
            int64_t *c = &count[q < p ? q : p];
            if (par) __atomic_fetch_add(c, 1, __ATOMIC_RELAXED);
            else (*c)++;
        }
    int64_t total = 0;
    for (int64_t i = 0; i < n; i++) { int64_t c = count[i]; count[i] = total; total += c; }
    /* a quarter more room only when the list no longer fits: asking for it
     * at every build regrew (and zeroed 64 bytes a slot of) the list at
     * each build of a bed whose pair count creeps up as it settles */
    if ((total > pl->cap || pl->cap == 0) &&
        tb_pairlist_reserve(pl, total + total / 4 + 16, s->has_history) != TB_OK)
        return tb_fail(err, TB_ENOMEM, "out of memory for %lld neighbour pairs", (long long)total);
    pl->n = total;
    memset(fill, 0, (size_t)n * sizeof *fill);
#pragma omp parallel for schedule(static) if (par)
    for (int64_t p = 0; p < n; p++)
        for (int32_t e = 0; e < found[p]; e++) {
            int32_t q = scratch[p * stride + e];
            int64_t row = q < p ? q : p;
            int32_t at = par ? __atomic_fetch_add(&fill[row], 1, __ATOMIC_RELAXED) : fill[row]++;
            pl->j[count[row] + at] = (int32_t)(q < p ? p : q);
        }

    /* the old list's per-i starts: kept by the build that made it, else
     * (a list read from a checkpoint) counted now */
    if (!pl->istart) pl->istart = malloc(((size_t)n + 1) * sizeof *pl->istart);
    if (!old->istart) old->istart = malloc(((size_t)n + 1) * sizeof *old->istart);
    if (!pl->istart || !old->istart) return tb_fail(err, TB_ENOMEM, "out of memory building the neighbour list");
    if (old->istart_n != n) list_starts(old, n, old->istart);
    const int64_t *ostart = old->istart;

#pragma omp parallel for schedule(static) if (n > TB_PARALLEL_MIN)
    for (int64_t i = 0; i < n; i++) {
        int64_t b = count[i];
        int64_t m = (i + 1 < n ? count[i + 1] : total) - b;
        sort_ints(pl->j + b, m);
        for (int64_t k = b; k < b + m; k++) pl->i[k] = (int32_t)i;
        if (pl->u) {
            /* merge-join with the old entries of i: both sorted by j */
            int64_t o = ostart[i], oe = ostart[i + 1];
            for (int64_t k = b; k < b + m; k++) {
                while (o < oe && old->j[o] < pl->j[k]) o++;
                if (o < oe && old->j[o] == pl->j[k] && old->u) pl->u[k] = old->u[o];
                else pl->u[k] = (tb_vec3){0.0, 0.0, 0.0};
                /* the force pass looks for a history to reset only where
                 * the last pass found a contact: a held history marks one */
                pl->contact[k] = tb_history_held(pl->u[k]) ? TB_TOUCH : TB_APART;
            }
        } else {
            memset(pl->contact + b, TB_APART, (size_t)m);
        }
    }
    for (int64_t i = 0; i < n; i++) pl->istart[i] = count[i];
    pl->istart[n] = total;
    pl->istart_n = n;

    memcpy(s->pos_at_build, s->pos, (size_t)n * sizeof *s->pos);
    s->builds++;
    return TB_OK;
}

double tb_neighbor_max_disp2(const tb_sim *s)
{
    double m = 0.0;
#pragma omp parallel for schedule(static) reduction(max : m) if (s->n > TB_PARALLEL_MIN)
    for (int64_t p = 0; p < s->n; p++) {
        double d2 = tb_neighbor_disp2(s, p);
        if (d2 > m) m = d2;
    }
    return m;
}
