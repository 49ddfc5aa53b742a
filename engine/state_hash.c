/* The state hash (docs/checkpoint.md, "State hash"): XXH3-128, streamed over
 * everything that decides the future of a run, each item preceded by a short
 * ASCII tag (with its NUL) so that no two different states can be laid out as
 * the same byte stream. Numbers are hashed as their in-memory bytes, which on
 * the little-endian machines we build for are the IEEE 754 / two's complement
 * little-endian bytes the checkpoint stores. */
#include "state_hash.h"

#include <stdio.h>
#include <string.h>

#define XXH_STATIC_LINKING_ONLY  /* XXH3_state_t on the stack */
#include <xxhash.h>

_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
               "the state hash is defined over little-endian bytes");
_Static_assert(sizeof(tb_vec3) == 3 * sizeof(double), "tb_vec3 must be 3 packed doubles");
_Static_assert(sizeof(double) == 8, "IEEE 754 binary64 expected");

static void put(XXH3_state_t *h, const char *tag, const void *data, size_t len)
{
    XXH3_128bits_update(h, tag, strlen(tag) + 1);
    if (len) XXH3_128bits_update(h, data, len);
}

static void put_i64(XXH3_state_t *h, const char *tag, int64_t v)
{
    put(h, tag, &v, sizeof v);
}

/* doubles enter as their bits (memcpy), so -0.0 and 0.0 differ, as they may
 * in the trajectory */
static void put_f64(XXH3_state_t *h, const char *tag, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    put(h, tag, &bits, sizeof bits);
}

/* A history entry is kept (written to the checkpoint, hashed) when any of
 * its components has a bit pattern other than +0.0's: -0.0 counts as
 * non-zero, so the kept table reproduces the state bit for bit. The
 * checkpoint writer (checkpoint.c, history_kept) applies the same test. */
static int tb_state_history_kept(const tb_vec3 *u)
{
    static const tb_vec3 zero = {0.0, 0.0, 0.0};
    return memcmp(u, &zero, sizeof zero) != 0;
}

void tb_state_hash(const tb_sim *s, char hex[33])
{
    XXH3_state_t state;
    XXH3_INITSTATE(&state);
    XXH3_state_t *h = &state;
    XXH3_128bits_reset(h);

    size_t n = s->n > 0 ? (size_t)s->n : 0;
    put_i64(h, "n", s->n);
    put_i64(h, "step", s->step);
    put_f64(h, "dt", s->dt);
    put_f64(h, "grow_scale0", s->grow_scale0);
    put_i64(h, "grow_steps", s->grow_steps);
    put(h, "rng", s->rng, sizeof s->rng);

    char scene_hex[33];
    tb_scene_physics_hash(&s->scene, scene_hex);
    put(h, "scene", scene_hex, 32);

    put(h, "id", s->id, n * sizeof *s->id);
    put(h, "species", s->species, n * sizeof *s->species);
    put(h, "diameter", s->diameter, n * sizeof *s->diameter);
    put(h, "pos", s->pos, n * sizeof *s->pos);
    put(h, "vel", s->vel, n * sizeof *s->vel);
    put(h, "omega", s->omega, n * sizeof *s->omega);
    put(h, "force", s->force, n * sizeof *s->force);
    put(h, "torque", s->torque, n * sizeof *s->torque);
    if (s->wall_u) put(h, "wall_u", s->wall_u, n * sizeof *s->wall_u);
    if (s->plate_u[0]) put(h, "plate0_u", s->plate_u[0], n * sizeof *s->plate_u[0]);
    if (s->plate_u[1]) put(h, "plate1_u", s->plate_u[1], n * sizeof *s->plate_u[1]);

    /* The history table: its kept entries in pair-list order, which is
     * sorted by particle index (i, j). Today id[p] == p, so this is also id
     * order and canonical. If particles are ever reordered (e.g. sorted by
     * cell for locality), this traversal must become an id-sorted one, or
     * two equal states would hash differently. */
    const tb_pairlist *pl = &s->pairs;
    int64_t kept = 0;
    if (pl->u)
        for (int64_t k = 0; k < pl->n; k++) kept += tb_state_history_kept(&pl->u[k]);
    put_i64(h, "history", kept);
    if (pl->u)
        for (int64_t k = 0; k < pl->n; k++) {
            if (!tb_state_history_kept(&pl->u[k])) continue;
            int32_t ids[2] = {s->id[pl->i[k]], s->id[pl->j[k]]};
            XXH3_128bits_update(h, ids, sizeof ids);
            XXH3_128bits_update(h, &pl->u[k], sizeof pl->u[k]);
        }

    XXH128_hash_t d = XXH3_128bits_digest(h);

    XXH128_canonical_t c;
    XXH128_canonicalFromHash(&c, d);  /* big-endian: high 64 bits first */
    for (int b = 0; b < 16; b++) snprintf(hex + 2 * b, 3, "%02x", c.digest[b]);
    hex[32] = '\0';
}
