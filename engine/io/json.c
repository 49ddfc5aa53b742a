#include "json.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void put_string(FILE *f, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    fputc('"', f);
    while (*p) {
        unsigned char c = *p;
        if (c == '"' || c == '\\') {
            fputc('\\', f);
            fputc(c, f);
            p++;
        } else if (c < 0x20) {
            fprintf(f, "\\u%04x", c);
            p++;
        } else if (c < 0x80) {
            fputc(c, f);
            p++;
        } else {
            /* a well-formed UTF-8 sequence is copied, anything else (a path
             * in another encoding) is one U+FFFD per byte: the record stays JSON */
            int len = c >= 0xf5 ? 0 : c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 ? 2 : 0;
            int good = len > 0;
            for (int k = 1; good && k < len; k++) good = (p[k] & 0xc0) == 0x80;
            if (good && len == 3 && ((c == 0xe0 && p[1] < 0xa0) || (c == 0xed && p[1] >= 0xa0)))
                good = 0;   /* overlong, or a surrogate */
            if (good && len == 4 && ((c == 0xf0 && p[1] < 0x90) || (c == 0xf4 && p[1] >= 0x90)))
                good = 0;   /* overlong, or beyond U+10FFFF */
            if (good) {
                fwrite(p, 1, (size_t)len, f);
                p += len;
            } else {
                fputs("\\ufffd", f);
                p++;
            }
        }
    }
    fputc('"', f);
}

/* The separator before a member, and its name. */
static void member(tb_json *j, const char *key)
{
    if (j->depth > 0 && j->items[j->depth - 1]++) fputs(", ", j->f);
    if (key) {
        put_string(j->f, key);
        fputs(": ", j->f);
    }
}

static void open_container(tb_json *j, const char *key, char open, char close)
{
    member(j, key);
    fputc(open, j->f);
    if (j->depth < TB_JSON_DEPTH) {
        j->close[j->depth] = close;
        j->items[j->depth] = 0;
        j->depth++;
    }
}

void tb_json_begin(tb_json *j, FILE *f)
{
    memset(j, 0, sizeof *j);
    j->f = f;
    open_container(j, NULL, '{', '}');
}

void tb_json_object(tb_json *j, const char *key) { open_container(j, key, '{', '}'); }
void tb_json_array(tb_json *j, const char *key) { open_container(j, key, '[', ']'); }

void tb_json_end(tb_json *j)
{
    if (j->depth > 0) fputc(j->close[--j->depth], j->f);
}

void tb_json_str(tb_json *j, const char *key, const char *v)
{
    member(j, key);
    if (v) put_string(j->f, v);
    else fputs("null", j->f);
}

void tb_json_num(tb_json *j, const char *key, double v)
{
    member(j, key);
    if (!isfinite(v)) {
        fputs("null", j->f);
        return;
    }
    char buf[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) break;
    }
    /* a double always reads as one ("2.0", not "2"): its type does not
     * depend on its value in a typed reader */
    if (!strpbrk(buf, ".eE")) strcat(buf, ".0");
    fputs(buf, j->f);
}

void tb_json_int(tb_json *j, const char *key, int64_t v)
{
    member(j, key);
    fprintf(j->f, "%lld", (long long)v);
}

void tb_json_uint(tb_json *j, const char *key, uint64_t v)
{
    member(j, key);
    fprintf(j->f, "%llu", (unsigned long long)v);
}

void tb_json_bool(tb_json *j, const char *key, int v)
{
    member(j, key);
    fputs(v ? "true" : "false", j->f);
}

void tb_json_null(tb_json *j, const char *key)
{
    member(j, key);
    fputs("null", j->f);
}

int tb_json_finish(tb_json *j)
{
    while (j->depth > 0) tb_json_end(j);
    fputc('\n', j->f);
    return fflush(j->f) || ferror(j->f) ? -1 : 0;
}
