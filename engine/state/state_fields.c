/* The state table (state_fields.h) and the checks of the values the reader
 * takes from a checkpoint. */
#include "state_fields.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- checks */

/* ids: a permutation of 0..n-1 (today id[p] == p) */
static int check_ids(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen)
{
    (void)f;
    int64_t n = s->n;
    int32_t *index_of = malloc((size_t)(n ? n : 1) * sizeof *index_of);
    if (!index_of) return snprintf(why, whylen, "out of memory"), 1;
    int rc = 0;
    for (int64_t p = 0; p < n; p++) index_of[p] = -1;
    for (int64_t p = 0; p < n && !rc; p++) {
        int32_t id = s->id[p];
        if (id < 0 || id >= n) {
            snprintf(why, whylen, "particle %lld has id %d, outside 0..%lld", (long long)p, id,
                     (long long)n - 1);
            rc = 1;
        } else if (index_of[id] >= 0) {
            snprintf(why, whylen, "particle id %d appears twice (particles %d and %lld)", id,
                     index_of[id], (long long)p);
            rc = 1;
        } else {
            index_of[id] = (int32_t)p;
        }
    }
    free(index_of);
    return rc;
}

/* a species code indexes the scene's species */
static int check_species(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen)
{
    (void)f;
    for (int64_t p = 0; p < s->n; p++)
        if (s->species[p] < 0 || s->species[p] >= s->scene.nspecies) {
            snprintf(why, whylen, "particle %d has species %d, outside 0..%d", s->id[p],
                     s->species[p], s->scene.nspecies - 1);
            return 1;
        }
    return 0;
}

/* every element finite and > 0 (a float64 vector) */
static int check_positive(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen)
{
    const double *v = tb_sf_data(s, f);
    for (int64_t p = 0; p < s->n; p++)
        if (!isfinite(v[p]) || !(v[p] > 0.0)) {
            snprintf(why, whylen, "particle %d has %s %g", s->id[p], tb_sf_basename(f->path), v[p]);
            return 1;
        }
    return 0;
}

/* every element finite (a float64 table) */
static int check_finite(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen)
{
    const double *v = tb_sf_data(s, f);
    size_t w = tb_sf_width(f);
    for (int64_t p = 0; p < s->n; p++)
        for (size_t c = 0; c < w; c++)
            if (!isfinite(v[(size_t)p * w + c])) {
                snprintf(why, whylen, "particle %d has a non-finite %s", s->id[p],
                         tb_sf_basename(f->path));
                return 1;
            }
    return 0;
}

/* an int64 scalar >= 0 */
static int check_nonnegative(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen)
{
    int64_t v;
    memcpy(&v, tb_sf_data(s, f), sizeof v);
    if (v >= 0) return 0;
    snprintf(why, whylen, "bad clock: %s = %lld is negative", f->path, (long long)v);
    return 1;
}

/* a float64 scalar, finite and > 0 */
static int check_positive_scalar(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen)
{
    double v;
    memcpy(&v, tb_sf_data(s, f), sizeof v);
    if (isfinite(v) && v > 0.0) return 0;
    snprintf(why, whylen, "bad clock: %s = %g is not a finite number > 0", f->path, v);
    return 1;
}

/* dt: the scene's, bit for bit (dt = auto resolved when the run started) */
static int check_scene_dt(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen)
{
    (void)f;
    if (memcmp(&s->dt, &s->scene.dt, sizeof s->dt) == 0) return 0;
    snprintf(why, whylen, "dt = %.17g, but the scene's is %.17g", s->dt, s->scene.dt);
    return 1;
}

/* ------------------------------------------------------- derived values */

static double derive_time(const tb_sim *s)
{
    return tb_sim_time(s);
}

/* the drum's angle, in [0, 2 pi) */
static double derive_drum_angle(const tb_sim *s)
{
    return fmod(s->scene.omega * tb_sim_time(s), 2.0 * M_PI);
}

/* ----------------------------------------------------------------- table */

#define SCALAR(tag, path, type, count, member, check) \
    {tag, path, NULL, TB_SF_SCALAR, type, count, offsetof(tb_sim, member), 0, check, NULL}
#define PARTICLES(tag, path, type, cols, member, flags, check) \
    {tag, path, NULL, TB_SF_PARTICLES, type, cols, offsetof(tb_sim, member), flags, check, NULL}
#define DERIVED(name, derive) {name, name, NULL, TB_SF_DERIVED, TB_SF_F64, 0, 0, 0, NULL, derive}

/* In state-hash order (docs/checkpoint.md, "State hash"): reordering rows
 * changes every state hash. */
const tb_state_field tb_state_fields[] = {
    {"n", "n_particles", NULL, TB_SF_COUNT, TB_SF_I64, 0, offsetof(tb_sim, n), 0, NULL, NULL},
    SCALAR("step", "step", TB_SF_I64, 0, step, check_nonnegative),
    DERIVED("time", derive_time),
    DERIVED("drum_angle", derive_drum_angle),
    SCALAR("dt", "dt", TB_SF_F64, 0, dt, check_scene_dt),
    SCALAR("grow_scale0", "grow_scale0", TB_SF_F64, 0, grow_scale0, check_positive_scalar),
    SCALAR("grow_steps", "grow_steps", TB_SF_I64, 0, grow_steps, check_nonnegative),
    SCALAR("rng", "rng", TB_SF_U64, 4, rng, NULL),
    {"scene", "scene_hash", NULL, TB_SF_SCENE, TB_SF_I32, 0, offsetof(tb_sim, scene), 0, NULL, NULL},
    PARTICLES("id", "/particles/id", TB_SF_I32, 0, id, 0, check_ids),
    PARTICLES("species", "/particles/species", TB_SF_I32, 0, species, 0, check_species),
    PARTICLES("diameter", "/particles/diameter", TB_SF_F64, 0, diameter, 0, check_positive),
    PARTICLES("pos", "/particles/position", TB_SF_F64, 3, pos, 0, check_finite),
    PARTICLES("vel", "/particles/velocity", TB_SF_F64, 3, vel, 0, check_finite),
    PARTICLES("omega", "/particles/angular_velocity", TB_SF_F64, 3, omega, 0, check_finite),
    PARTICLES("force", "/particles/force", TB_SF_F64, 3, force, 0, check_finite),
    PARTICLES("torque", "/particles/torque", TB_SF_F64, 3, torque, 0, check_finite),
    PARTICLES("wall_u", "/walls/wall_u", TB_SF_F64, 3, wall_u, TB_SF_OPTIONAL, check_finite),
    PARTICLES("plate0_u", "/walls/plate0_u", TB_SF_F64, 3, plate_u[0], TB_SF_OPTIONAL, check_finite),
    PARTICLES("plate1_u", "/walls/plate1_u", TB_SF_F64, 3, plate_u[1], TB_SF_OPTIONAL, check_finite),
    {"history", "/contacts/pair_id", "/contacts/u", TB_SF_PAIRS, TB_SF_F64, 3,
     offsetof(tb_sim, pairs), 0, NULL, NULL},
};
const size_t tb_state_nfields = sizeof tb_state_fields / sizeof tb_state_fields[0];
_Static_assert(sizeof tb_state_fields / sizeof tb_state_fields[0] <= TB_STATE_NFIELDS_MAX,
               "raise TB_STATE_NFIELDS_MAX");

const char *const tb_state_groups[] = {"/particles", "/contacts", "/walls"};
const size_t tb_state_ngroups = sizeof tb_state_groups / sizeof tb_state_groups[0];

/* --------------------------------------------------------------- access */

size_t tb_sf_type_size(tb_sf_type t)
{
    return t == TB_SF_I32 ? 4 : 8;
}

size_t tb_sf_width(const tb_state_field *f)
{
    return f->count > 0 ? (size_t)f->count : 1;
}

void *tb_sf_data_mut(tb_sim *s, const tb_state_field *f)
{
    char *at = (char *)s + f->offset;
    if (f->kind != TB_SF_PARTICLES) return at;
    void *p;
    memcpy(&p, at, sizeof p);   /* the member is a typed pointer */
    return p;
}

const void *tb_sf_data(const tb_sim *s, const tb_state_field *f)
{
    return tb_sf_data_mut((tb_sim *)s, f);
}

size_t tb_sf_bytes(const tb_sim *s, const tb_state_field *f)
{
    size_t one = tb_sf_width(f) * tb_sf_type_size(f->type);
    if (f->kind != TB_SF_PARTICLES) return one;
    return (s->n > 0 ? (size_t)s->n : 0) * one;
}

int tb_sf_present(const tb_sim *s, const tb_state_field *f)
{
    if (f->kind == TB_SF_PAIRS) return s->has_history != 0;
    if (f->kind == TB_SF_PARTICLES && (f->flags & TB_SF_OPTIONAL)) return tb_sf_data(s, f) != NULL;
    return 1;
}

const char *tb_sf_basename(const char *path)
{
    const char *b = strrchr(path, '/');
    return b ? b + 1 : path;
}

int tb_state_pair_kept(const tb_vec3 *u)
{
    static const tb_vec3 zero = {0.0, 0.0, 0.0};
    return memcmp(u, &zero, sizeof zero) != 0;
}

/* ------------------------------------------------------------ comparison */

/* the kept entries of a's and b's pair lists, in order */
static int pairs_equal(const tb_sim *a, const tb_sim *b)
{
    const tb_pairlist *pa = &a->pairs, *pb = &b->pairs;
    int64_t ka = 0, kb = 0, na = pa->u ? pa->n : 0, nb = pb->u ? pb->n : 0;
    for (;;) {
        while (ka < na && !tb_state_pair_kept(&pa->u[ka])) ka++;
        while (kb < nb && !tb_state_pair_kept(&pb->u[kb])) kb++;
        if (ka == na || kb == nb) return ka == na && kb == nb;
        if (a->id[pa->i[ka]] != b->id[pb->i[kb]] || a->id[pa->j[ka]] != b->id[pb->j[kb]] ||
            memcmp(&pa->u[ka], &pb->u[kb], sizeof(tb_vec3)) != 0)
            return 0;
        ka++;
        kb++;
    }
}

int tb_state_field_equal(const tb_sim *a, const tb_sim *b, const tb_state_field *f)
{
    switch (f->kind) {
    case TB_SF_COUNT:
    case TB_SF_SCALAR:
        return memcmp(tb_sf_data(a, f), tb_sf_data(b, f), tb_sf_bytes(a, f)) == 0;
    case TB_SF_PARTICLES:
        if (a->n != b->n || tb_sf_present(a, f) != tb_sf_present(b, f)) return 0;
        return !tb_sf_present(a, f) || memcmp(tb_sf_data(a, f), tb_sf_data(b, f), tb_sf_bytes(a, f)) == 0;
    case TB_SF_SCENE: {
        char ha[33], hb[33];
        tb_scene_physics_hash(&a->scene, ha);
        tb_scene_physics_hash(&b->scene, hb);
        return strcmp(ha, hb) == 0;
    }
    case TB_SF_PAIRS:
        return pairs_equal(a, b);
    case TB_SF_DERIVED: {
        double x = f->derive(a), y = f->derive(b);
        return memcmp(&x, &y, sizeof x) == 0;
    }
    }
    return 0;
}

const char *tb_state_diff(const tb_sim *a, const tb_sim *b)
{
    if (a->n != b->n) return "n";   /* before any row compares tables of different lengths */
    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind != TB_SF_DERIVED && !tb_state_field_equal(a, b, f)) return f->tag;
    }
    return NULL;
}
