#include "neighbor.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pairlist.h"

/* Partners kept per particle in the build's first scan; more are found by a
 * second scan of that particle only. A big sphere among small ones has
 * about 25 partners with j > i within d_ij + skin. */
#define TB_NB_STRIDE 48

int tb_neighbor_init(tb_sim *s, double skin, tb_error *err)
{
    const tb_scene *sc = &s->scene;
    double R = 0.5 * sc->diameter;
    s->skin = skin;
    /* a cell holds every partner within the largest d_ij + skin */
    s->cell_size = s->dmax + skin;
    double lo[3] = {-R - s->cell_size, -R - s->cell_size, -s->cell_size};
    double hi[3] = {R + s->cell_size, R + s->cell_size, sc->length + s->cell_size};
    /* counted in double and range-checked before any cast: a drum huge
     * against its particles (or a NaN size) is refused, not wrapped */
    double cells = 1.0, along[3];
    for (int a = 0; a < 3; a++) {
        along[a] = fmax(1.0, floor((hi[a] - lo[a]) / s->cell_size));
        cells *= along[a];
    }
    if (!(cells <= (double)TB_MAX_CELLS))
        return tb_fail(err, TB_EINVAL, "%s: [drum] diameter %.6g, length %.6g: with particles of at "
                       "most %.6g the neighbour grid would have %.3g cells, more than %lld (2^28)",
                       sc->path, sc->diameter, sc->length, s->dmax, cells, (long long)TB_MAX_CELLS);
    int64_t total = 1;
    for (int a = 0; a < 3; a++) {
        s->cell_origin[a] = lo[a];
        s->ncell[a] = (int)along[a];
        total *= s->ncell[a];
    }
    free(s->cell_start); free(s->cell_items); free(s->cell_of); free(s->pair_count);
    free(s->nb_scratch); free(s->cell_xyzd);
    s->cell_xyzd = malloc(((size_t)s->n + 1) * 4 * sizeof *s->cell_xyzd);
    s->nb_scratch = malloc(((size_t)s->n + 1) * TB_NB_STRIDE * sizeof *s->nb_scratch);
    s->cell_start = calloc((size_t)total + 1, sizeof *s->cell_start);
    s->cell_items = calloc((size_t)s->n + 1, sizeof *s->cell_items);
    s->cell_of = calloc((size_t)s->n + 1, sizeof *s->cell_of);
    s->pair_count = calloc((size_t)s->n + 1, sizeof *s->pair_count);
    if (!s->cell_start || !s->cell_items || !s->cell_of || !s->pair_count || !s->nb_scratch ||
        !s->cell_xyzd)
        return tb_fail(err, TB_ENOMEM, "out of memory for %lld cells", (long long)total);
    return TB_OK;
}

/* A particle outside the grid (it has left the drum) is clamped into the
 * edge cells: it still finds its neighbours there, and the blow-up check
 * reports it. */
static int cell_coord(const tb_sim *s, double x, int a)
{
    /* clamped in double, before the cast: a particle far outside (or NaN)
     * must not overflow the conversion */
    double c = floor((x - s->cell_origin[a]) / s->cell_size);
    if (!(c >= 0.0)) return 0;  /* also NaN */
    if (c >= (double)s->ncell[a]) return s->ncell[a] - 1;
    return (int)c;
}

static void bin_particles(tb_sim *s)
{
    int nx = s->ncell[0], ny = s->ncell[1], nz = s->ncell[2];
    int64_t ncells = (int64_t)nx * ny * nz;
    memset(s->cell_start, 0, (size_t)(ncells + 1) * sizeof *s->cell_start);
    for (int64_t p = 0; p < s->n; p++) {
        int cx = cell_coord(s, s->pos[p].x, 0), cy = cell_coord(s, s->pos[p].y, 1);
        int cz = cell_coord(s, s->pos[p].z, 2);
        int32_t c = (int32_t)(((int64_t)cz * ny + cy) * nx + cx);
        s->cell_of[p] = c;
        s->cell_start[c + 1]++;
    }
    for (int64_t c = 0; c < ncells; c++) s->cell_start[c + 1] += s->cell_start[c];
    /* counting sort, particles within a cell in index order */
    int32_t *fillp = s->cell_start;  /* reuse: shift back afterwards */
    for (int64_t p = 0; p < s->n; p++) s->cell_items[fillp[s->cell_of[p]]++] = (int32_t)p;
    for (int64_t c = ncells; c > 0; c--) s->cell_start[c] = s->cell_start[c - 1];
    s->cell_start[0] = 0;
    /* the scan reads candidates cell by cell: give it their coordinates and
     * diameters contiguously, in cell order */
    for (int64_t q = 0; q < s->n; q++) {
        int32_t p = s->cell_items[q];
        s->cell_xyzd[4 * q + 0] = s->pos[p].x;
        s->cell_xyzd[4 * q + 1] = s->pos[p].y;
        s->cell_xyzd[4 * q + 2] = s->pos[p].z;
        s->cell_xyzd[4 * q + 3] = s->diameter[p];
    }
}

/* Visits the partners j > i of particle i within d_ij + skin, storing the
 * first `cap` of them in out (out may be NULL). Returns the count. */
static int64_t scan_partners(const tb_sim *s, int64_t i, int32_t *out, int64_t cap)
{
    int nx = s->ncell[0], ny = s->ncell[1], nz = s->ncell[2];
    int32_t c = s->cell_of[i];
    int cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    tb_vec3 ri = s->pos[i];
    double di = s->diameter[i];
    int64_t count = 0;
    for (int dz = -1; dz <= 1; dz++) {
        int z = cz + dz;
        if (z < 0 || z >= nz) continue;
        for (int dy = -1; dy <= 1; dy++) {
            int y = cy + dy;
            if (y < 0 || y >= ny) continue;
            for (int dx = -1; dx <= 1; dx++) {
                int x = cx + dx;
                if (x < 0 || x >= nx) continue;
                int32_t cc = (z * ny + y) * nx + x;
                for (int32_t q = s->cell_start[cc]; q < s->cell_start[cc + 1]; q++) {
                    int32_t j = s->cell_items[q];
                    if (j <= i) continue;
                    const double *c4 = s->cell_xyzd + 4 * (int64_t)q;
                    double ddx = ri.x - c4[0], ddy = ri.y - c4[1], ddz = ri.z - c4[2];
                    double cut = 0.5 * (di + c4[3]) + s->skin;
                    if (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut) {
                        if (out && count < cap) out[count] = j;
                        count++;
                    }
                }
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
    bin_particles(s);

    /* the current list becomes the previous one; its histories are looked up
     * by (i, j) while the new one is filled */
    tb_pairlist tmp = s->pairs_prev;
    s->pairs_prev = s->pairs;
    s->pairs = tmp;
    tb_pairlist *old = &s->pairs_prev, *pl = &s->pairs;

    /* one scan into a fixed-stride scratch (partners of i at i * stride);
     * only a particle with more partners than that is scanned again */
    int64_t *count = s->pair_count;
    int32_t *scratch = s->nb_scratch;
    const int64_t stride = TB_NB_STRIDE;
#pragma omp parallel for schedule(static) if (n > TB_PARALLEL_MIN)
    for (int64_t i = 0; i < n; i++) count[i] = scan_partners(s, i, scratch + i * stride, stride);
    int64_t total = 0;
    for (int64_t i = 0; i < n; i++) { int64_t c = count[i]; count[i] = total; total += c; }
    if (tb_pairlist_reserve(pl, total + total / 4 + 16, s->has_history) != TB_OK)
        return tb_fail(err, TB_ENOMEM, "out of memory for %lld neighbour pairs", (long long)total);
    pl->n = total;

    /* old list's per-i starts, in a scratch array of gstart's size */
    int64_t *ostart = calloc((size_t)n + 1, sizeof *ostart);
    if (!ostart) return tb_fail(err, TB_ENOMEM, "out of memory building the neighbour list");
    list_starts(old, n, ostart);

#pragma omp parallel for schedule(static) if (n > TB_PARALLEL_MIN)
    for (int64_t i = 0; i < n; i++) {
        int64_t b = count[i];
        int64_t m = (i + 1 < n ? count[i + 1] : total) - b;
        if (m <= stride)
            memcpy(pl->j + b, scratch + i * stride, (size_t)m * sizeof *pl->j);
        else
            scan_partners(s, i, pl->j + b, m);
        sort_ints(pl->j + b, m);
        for (int64_t k = b; k < b + m; k++) pl->i[k] = (int32_t)i;
        if (pl->u) {
            /* merge-join with the old entries of i: both sorted by j */
            int64_t o = ostart[i], oe = ostart[i + 1];
            for (int64_t k = b; k < b + m; k++) {
                while (o < oe && old->j[o] < pl->j[k]) o++;
                if (o < oe && old->j[o] == pl->j[k] && old->u) pl->u[k] = old->u[o];
                else pl->u[k] = (tb_vec3){0.0, 0.0, 0.0};
            }
        }
    }
    free(ostart);

    /* gather index: for each particle its pair slots in partner-id order
     * (partners below it, where it is j, then partners above, where it is i),
     * so that force sums never depend on the list or the thread count */
    if (!pl->gstart) {
        pl->gstart = calloc((size_t)n + 1, sizeof *pl->gstart);
        if (!pl->gstart) return tb_fail(err, TB_ENOMEM, "out of memory for the gather index");
    }
    if (pl->gcap < 2 * pl->cap) {
        free(pl->gpair);
        pl->gcap = 2 * pl->cap;
        pl->gpair = malloc((size_t)pl->gcap * sizeof *pl->gpair);
        if (!pl->gpair) { pl->gcap = 0; return tb_fail(err, TB_ENOMEM, "out of memory for the gather index"); }
    }
    int64_t *gs = pl->gstart;
    for (int64_t p = 0; p <= n; p++) gs[p] = 0;
    for (int64_t k = 0; k < total; k++) { gs[pl->i[k] + 1]++; gs[pl->j[k] + 1]++; }
    for (int64_t p = 0; p < n; p++) gs[p + 1] += gs[p];
    for (int64_t p = 0; p < n; p++) count[p] = gs[p];
    for (int64_t k = 0; k < total; k++) pl->gpair[count[pl->j[k]]++] = -(k + 1);
    for (int64_t k = 0; k < total; k++) pl->gpair[count[pl->i[k]]++] = k + 1;

    memcpy(s->pos_at_build, s->pos, (size_t)n * sizeof *s->pos);
    s->builds++;
    return TB_OK;
}

double tb_neighbor_max_disp2(const tb_sim *s)
{
    double m = 0.0;
#pragma omp parallel for schedule(static) reduction(max : m) if (s->n > TB_PARALLEL_MIN)
    for (int64_t p = 0; p < s->n; p++) {
        double dx = s->pos[p].x - s->pos_at_build[p].x, dy = s->pos[p].y - s->pos_at_build[p].y,
               dz = s->pos[p].z - s->pos_at_build[p].z;
        double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 != d2) d2 = INFINITY;  /* a NaN position forces a rebuild and the check */
        if (d2 > m) m = d2;
    }
    return m;
}
