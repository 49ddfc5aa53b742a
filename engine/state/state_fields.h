/* The state table: one row per item of tb_sim that decides the future of a
 * run (docs/checkpoint.md). The checkpoint writer, the checkpoint reader and
 * the state hash all walk this one table, in its order; a new state field is
 * one row here (and its line in docs/checkpoint.md).
 *
 * The model is REBOUND's field descriptors (src/binarydata.c): a type, a
 * name, the offset in the struct and the rule that gives the element count.
 * What a kind of row means in the file and in the hash is coded once per
 * kind by each consumer (checkpoint.c, state_hash.c); the rows only name
 * fields. */
#ifndef TB_STATE_FIELDS_H
#define TB_STATE_FIELDS_H

#include <stddef.h>
#include <stdint.h>

#include "sim.h"

/* Element types, as stored (little-endian) and as hashed (their in-memory
 * bytes). */
typedef enum { TB_SF_I32, TB_SF_I64, TB_SF_U64, TB_SF_F64 } tb_sf_type;

typedef enum {
    /* int64 root attribute: the particle count N, the row count of every
     * TB_SF_PARTICLES table; read first and bounded by the file's size */
    TB_SF_COUNT,
    /* root attribute of `count` elements (0: a scalar) at `offset` */
    TB_SF_SCALAR,
    /* the scene's physics hash (tb_scene_physics_hash of s->scene): a
     * 32-hex string attribute that must match the run's scene */
    TB_SF_SCENE,
    /* dataset of N rows x `count` columns (0: a vector) behind the pointer
     * at `offset`; with TB_SF_OPTIONAL, present exactly when tb_sim_create
     * allocated it (the scene decides) */
    TB_SF_PARTICLES,
    /* the contact history table: the pairs of s->pairs with kept u
     * (tb_state_pair_kept), as (id_i, id_j) in `path` and u in `path2`;
     * present exactly when s->has_history */
    TB_SF_PAIRS,
    /* float64 root attribute that `derive` computes from the state, for
     * readers of the file: written, not read back, not hashed */
    TB_SF_DERIVED
} tb_sf_kind;

enum { TB_SF_OPTIONAL = 1 };

typedef struct tb_state_field tb_state_field;

/* Checks a field just read into s (the whole of s's particle tables are
 * read by then, the scalars after them): TB_OK, or non-zero with why[]
 * saying what is wrong, naming the particle or the value. */
typedef int (*tb_sf_check)(const tb_sim *s, const tb_state_field *f, char *why, size_t whylen);

struct tb_state_field {
    const char *tag;     /* its name in the state hash */
    const char *path;    /* root attribute name, or dataset path */
    const char *path2;   /* TB_SF_PAIRS: the dataset of u */
    tb_sf_kind kind;
    /* type, count, offset: what TB_SF_COUNT, TB_SF_SCALAR and
     * TB_SF_PARTICLES rows hold; the other two kinds' layouts are their
     * kind's (the offset names the member for the reader of the table) */
    tb_sf_type type;
    int count;           /* TB_SF_SCALAR: elements (0 scalar); TB_SF_PARTICLES: columns (0 vector) */
    size_t offset;       /* offsetof(tb_sim, ...) */
    unsigned flags;      /* TB_SF_OPTIONAL */
    tb_sf_check check;   /* NULL: any value is valid */
    double (*derive)(const tb_sim *s);   /* TB_SF_DERIVED */
};

/* The table, in state-hash order (at most TB_STATE_NFIELDS_MAX rows; the
 * TB_SF_DERIVED ones are not hashed). */
#define TB_STATE_NFIELDS_MAX 64
extern const tb_state_field tb_state_fields[];
extern const size_t tb_state_nfields;

/* The groups the datasets live in, in the order the writer creates them
 * (part of the layout: the bytes of a checkpoint follow it). */
extern const char *const tb_state_groups[];
extern const size_t tb_state_ngroups;

/* Bytes of one element. */
size_t tb_sf_type_size(tb_sf_type t);
/* Elements per row: a TB_SF_PARTICLES row's columns, a TB_SF_SCALAR's
 * values (1 for 0). */
size_t tb_sf_width(const tb_state_field *f);
/* The field's storage in s: the scalar itself, or (TB_SF_PARTICLES) the
 * array the pointer points to (NULL when absent). */
const void *tb_sf_data(const tb_sim *s, const tb_state_field *f);
void *tb_sf_data_mut(tb_sim *s, const tb_state_field *f);
/* Bytes the field holds in s (TB_SF_COUNT, TB_SF_SCALAR, TB_SF_PARTICLES). */
size_t tb_sf_bytes(const tb_sim *s, const tb_state_field *f);
/* Whether s has the field (an optional table, the history table). */
int tb_sf_present(const tb_sim *s, const tb_state_field *f);
/* The part of a path after its last '/' (a dataset's name in messages). */
const char *tb_sf_basename(const char *path);

/* Whether a and b hold the same bits in row f (the history: the same kept
 * entries in the same order; the scene: the same physics hash). */
int tb_state_field_equal(const tb_sim *a, const tb_sim *b, const tb_state_field *f);
/* The tag of the first row (not derived) in which a and b differ, or NULL:
 * the states are the same, as a checkpoint and the state hash see them. */
const char *tb_state_diff(const tb_sim *a, const tb_sim *b);

/* A history entry is kept (written, hashed) when any component's bits
 * differ from +0.0's: -0.0 counts as non-zero, so the kept table
 * reproduces the state bit for bit. */
int tb_state_pair_kept(const tb_vec3 *u);

#endif
