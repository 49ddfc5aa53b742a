/* The state hash (docs/checkpoint.md, "State hash"): XXH3-128, streamed over
 * everything that decides the future of a run, each item preceded by a short
 * ASCII tag (with its NUL) so that no two different states can be laid out as
 * the same byte stream. The items are the rows of the state table
 * (state_fields.c), in its order. Numbers are hashed as their in-memory bytes, which on
 * the little-endian machines we build for are the IEEE 754 / two's complement
 * little-endian bytes the checkpoint stores. */
#include "state_hash.h"

#include <stdio.h>
#include <string.h>

#define XXH_STATIC_LINKING_ONLY  /* XXH3_state_t on the stack */
#include <xxhash.h>

#include "state_fields.h"

_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
               "the state hash is defined over little-endian bytes");
_Static_assert(sizeof(tb_vec3) == 3 * sizeof(double), "tb_vec3 must be 3 packed doubles");
_Static_assert(sizeof(double) == 8, "IEEE 754 binary64 expected");

static void put(XXH3_state_t *h, const char *tag, const void *data, size_t len)
{
    XXH3_128bits_update(h, tag, strlen(tag) + 1);
    if (len) XXH3_128bits_update(h, data, len);
}

/* The history table: its kept entries in pair-list order, which is sorted
 * by particle index (i, j). Today id[p] == p, so this is also id order and
 * canonical. If particles are ever reordered (e.g. sorted by cell for
 * locality), this traversal must become an id-sorted one, or two equal
 * states would hash differently. */
static void put_pairs(XXH3_state_t *h, const char *tag, const tb_sim *s)
{
    const tb_pairlist *pl = &s->pairs;
    int64_t kept = 0;
    if (pl->u)
        for (int64_t k = 0; k < pl->n; k++) kept += tb_state_pair_kept(&pl->u[k]);
    put(h, tag, &kept, sizeof kept);
    if (pl->u)
        for (int64_t k = 0; k < pl->n; k++) {
            if (!tb_state_pair_kept(&pl->u[k])) continue;
            int32_t ids[2] = {s->id[pl->i[k]], s->id[pl->j[k]]};
            XXH3_128bits_update(h, ids, sizeof ids);
            XXH3_128bits_update(h, &pl->u[k], sizeof pl->u[k]);
        }
}

/* The rows of the state table in its order. An absent optional particle
 * table contributes nothing, not even its tag; the history table is hashed
 * whether the scene keeps one or not (then M = 0). Doubles enter as their bits, so
 * -0.0 and 0.0 differ, as they may in the trajectory. */
void tb_state_hash(const tb_sim *s, char hex[33])
{
    XXH3_state_t state;
    XXH3_INITSTATE(&state);
    XXH3_state_t *h = &state;
    XXH3_128bits_reset(h);

    for (size_t k = 0; k < tb_state_nfields; k++) {
        const tb_state_field *f = &tb_state_fields[k];
        if (f->kind == TB_SF_PARTICLES && !tb_sf_present(s, f)) continue;
        switch (f->kind) {
        case TB_SF_COUNT:
        case TB_SF_SCALAR:
        case TB_SF_PARTICLES:
            put(h, f->tag, tb_sf_data(s, f), tb_sf_bytes(s, f));
            break;
        case TB_SF_SCENE: {
            char scene_hex[33];
            tb_scene_physics_hash(&s->scene, scene_hex);
            put(h, f->tag, scene_hex, 32);
            break;
        }
        case TB_SF_PAIRS:
            put_pairs(h, f->tag, s);
            break;
        case TB_SF_DERIVED:   /* a function of what is hashed */
            break;
        }
    }

    XXH128_hash_t d = XXH3_128bits_digest(h);

    XXH128_canonical_t c;
    XXH128_canonicalFromHash(&c, d);  /* big-endian: high 64 bits first */
    for (int b = 0; b < 16; b++) snprintf(hex + 2 * b, 3, "%02x", c.digest[b]);
    hex[32] = '\0';
}
