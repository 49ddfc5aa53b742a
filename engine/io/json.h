/* A JSON writer for the machine-readable records of the command line
 * (`info --json`, `advance --json`; docs/json.md): one object
 * on one line, strings escaped (invalid UTF-8 becomes U+FFFD), doubles in
 * the fewest digits that read back to the same double, non-finite numbers
 * as null. */
#ifndef TB_JSON_H
#define TB_JSON_H

#include <stdint.h>
#include <stdio.h>

#define TB_JSON_DEPTH 16

typedef struct tb_json {
    FILE *f;
    int depth;
    char close[TB_JSON_DEPTH];   /* '}' or ']' for each open container */
    int items[TB_JSON_DEPTH];    /* members written so far in each */
} tb_json;

/* Opens the top-level object. */
void tb_json_begin(tb_json *j, FILE *f);
/* Members: key is the member's name inside an object, NULL inside an array. */
void tb_json_object(tb_json *j, const char *key);
void tb_json_array(tb_json *j, const char *key);
void tb_json_end(tb_json *j);
void tb_json_str(tb_json *j, const char *key, const char *v);   /* NULL: null */
void tb_json_num(tb_json *j, const char *key, double v);
void tb_json_int(tb_json *j, const char *key, int64_t v);
void tb_json_uint(tb_json *j, const char *key, uint64_t v);
void tb_json_bool(tb_json *j, const char *key, int v);
void tb_json_null(tb_json *j, const char *key);
/* Closes everything still open, ends the line, flushes. 0, or -1 if the
 * stream failed. */
int tb_json_finish(tb_json *j);

#endif
