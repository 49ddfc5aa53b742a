/* The neighbour list against a brute-force search written here: every pair
 * i < j with |r_i - r_j| < d_ij + skin, nothing else, in (i, j) order, for
 * the cell grids the engine chooses: two size classes for the paper's three
 * species and for a big-small binary, one grid for a single species. The
 * particles are strewn at random over the drum (overlaps do not matter to
 * a list) and a few outside it, as after a blow-up, where the grids clamp
 * them into their edge cells; the list is built again after every particle
 * has moved, as a run does. */
#include <stdlib.h>

#include "check.h"
#include "neighbor.h"
#include "scene_fixture.h"

static double uniform(uint64_t *x)   /* splitmix64, [0, 1) */
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

/* Compares s->pairs with the pairs found by testing every i < j. */
static void compare_with_brute_force(const char *name, const tb_sim *s)
{
    int64_t found = 0, missing = 0, extra = 0, k = 0;
    const tb_pairlist *pl = &s->pairs;
    int ordered = 1;
    for (int64_t i = 0; i < s->n; i++)
        for (int64_t j = i + 1; j < s->n; j++) {
            double dx = s->pos[i].x - s->pos[j].x, dy = s->pos[i].y - s->pos[j].y,
                   dz = s->pos[i].z - s->pos[j].z;
            double cut = 0.5 * (s->diameter[i] + s->diameter[j]) + s->skin;
            if (!(dx * dx + dy * dy + dz * dz < cut * cut)) continue;
            found++;
            /* the list holds it next, in (i, j) order */
            if (k < pl->n && pl->i[k] == i && pl->j[k] == j) k++;
            else {
                missing++;
                /* skip ahead past entries that are not pairs (counted below) */
                while (k < pl->n && (pl->i[k] < i || (pl->i[k] == i && pl->j[k] < j))) { extra++; k++; }
                if (k < pl->n && pl->i[k] == i && pl->j[k] == j) { k++; missing--; ordered = 0; }
            }
        }
    extra += pl->n - k;
    printf("%-34s %6lld particles, %d grid(s) (split at d = %.4g), %lld pairs: %lld missing, %lld extra\n",
           name, (long long)s->n, s->ngrids, s->class_split, (long long)found, (long long)missing,
           (long long)extra);
    CHECK(found > 5 * s->n / 2, "%s: too few pairs (%lld) to mean anything", name, (long long)found);
    CHECK(missing == 0 && extra == 0 && ordered && pl->n == found,
          "%s: list of %lld entries, %lld pairs: %lld missing, %lld extra", name, (long long)pl->n,
          (long long)found, (long long)missing, (long long)extra);
}

typedef struct species_spec { double d, spread, share; } species_spec;

static void run(const char *name, const species_spec *sp, int nsp, int64_t n, int want_grids)
{
    double R = 6.0, L = 10.0;
    tb_scene sc = fixture_scene(L, 2.0 * R, 0.2, 5.0, 1e-3);
    sc.nspecies = nsp;
    for (int c = 0; c < nsp; c++) {
        snprintf(sc.species[c].name, sizeof sc.species[c].name, "c%d", c);
        sc.species[c].diameter = sp[c].d;
        sc.species[c].spread = sp[c].spread;
        sc.species[c].volume_share = sp[c].share;
        for (int e = 0; e < nsp; e++) sc.gamma_s_pair[c][e] = 2.0, sc.mu_pair[c][e] = 0.1;
    }
    tb_sim s;
    CHECK(fixture_sim(&s, &sc, n, 1.0) == 0, "%s: sim", name);
    uint64_t seed = 12345;
    for (int64_t p = 0; p < n; p++) {
        /* species by count share; diameters uniform in [d - spread, d] */
        double u = uniform(&seed), acc = 0.0;
        int c = 0;
        for (; c < nsp - 1; c++) if (u < (acc += sp[c].share)) break;
        s.species[p] = c;
        s.diameter[p] = s.dcontact[p] = sp[c].d - sp[c].spread * uniform(&seed);
        double rho = R * sqrt(uniform(&seed)), phi = 2.0 * M_PI * uniform(&seed);
        s.pos[p] = (tb_vec3){rho * cos(phi), rho * sin(phi), L * uniform(&seed)};
    }
    /* outside the drum: beyond the wall, behind both plates, and a pair far
     * away together (each clamped into the edge cells of every grid) */
    s.pos[0] = (tb_vec3){R + 0.4, 0.1, 5.0};
    s.pos[1] = (tb_vec3){0.3, 0.2, -0.6};
    s.pos[2] = (tb_vec3){-0.2, 0.1, L + 0.7};
    s.pos[3] = (tb_vec3){3.0 * R, -2.0 * R, L + 40.0};
    s.pos[4] = (tb_vec3){3.0 * R + 0.5, -2.0 * R, L + 40.2};
    s.pos[5] = (tb_vec3){R + 0.4, 0.9, 5.3};
    tb_sim_set_masses(&s);
    s.dmax = 0.0;
    for (int64_t p = 0; p < n; p++) s.dmax = fmax(s.dmax, s.diameter[p]);
    CHECK(fixture_start(&s) == 0, "%s: start", name);
    CHECK(s.ngrids == want_grids, "%s: %d grids, expected %d", name, s.ngrids, want_grids);
    compare_with_brute_force(name, &s);

    /* everything moves by up to a skin; the list is built again */
    for (int64_t p = 6; p < n; p++) {
        s.pos[p].x += s.skin * (2.0 * uniform(&seed) - 1.0);
        s.pos[p].y += s.skin * (2.0 * uniform(&seed) - 1.0);
        s.pos[p].z += s.skin * (2.0 * uniform(&seed) - 1.0);
    }
    tb_error err;
    CHECK(tb_neighbor_build(&s, &err) == TB_OK, "%s: rebuild", name);
    char again[64];
    snprintf(again, sizeof again, "%s, rebuilt", name);
    compare_with_brute_force(again, &s);
    tb_sim_free(&s);
}

int main(void)
{
    double ds = pow(2.0, 1.0 / 6.0);
    /* the paper's three species, in its count proportions (equal volumes) */
    const species_spec paper[] = {{2.0 * ds, 0.2, 0.07}, {1.3 * ds, 0.2, 0.28}, {ds, 0.2, 0.65}};
    run("b, m, s (the paper)", paper, 3, 3000, 2);
    const species_spec binary[] = {{2.0 * ds, 0.2, 0.1}, {ds, 0.2, 0.9}};
    run("b, s", binary, 2, 3000, 2);
    const species_spec one[] = {{ds, 0.2, 1.0}};
    run("s alone", one, 1, 3000, 1);
    /* two species of nearly one size: a split would not pay */
    const species_spec close[] = {{1.05 * ds, 0.1, 0.5}, {ds, 0.1, 0.5}};
    run("two of nearly one size", close, 2, 3000, 1);
    return check_report("test_neighbor_list");
}
