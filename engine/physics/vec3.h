/* The 3-vector and its helpers for the hot loops (inline, no FMA:
 * -ffp-contract=off). Needs nothing of the simulation state. */
#ifndef TB_VEC3_H
#define TB_VEC3_H

typedef struct { double x, y, z; } tb_vec3;

static inline tb_vec3 v3(double x, double y, double z) { tb_vec3 r = {x, y, z}; return r; }
static inline tb_vec3 v3_add(tb_vec3 a, tb_vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline tb_vec3 v3_sub(tb_vec3 a, tb_vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline tb_vec3 v3_scale(tb_vec3 a, double s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline double v3_dot(tb_vec3 a, tb_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline tb_vec3 v3_cross(tb_vec3 a, tb_vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

#endif
