/* One reporting path for every failure: a message that names the file, line,
 * key, step or particle, filled in where the failure is found and printed once
 * by the command line. Functions that can fail return 0 on success and a
 * negative TB_E* code otherwise. */
#ifndef TB_ERROR_H
#define TB_ERROR_H

enum {
    TB_OK = 0,
    TB_EINVAL = -1,   /* bad input: scene, CSV, checkpoint contents, options */
    TB_EIO = -2,      /* a file could not be read or written */
    TB_ENOMEM = -3,   /* an allocation failed */
    TB_EBLOWUP = -4,  /* the numerics failed: NaN, runaway overlap, escape */
    TB_EBUSY = -5     /* another invocation holds the run */
};

typedef struct tb_error {
    char msg[2048];
} tb_error;

/* printf-style; appends nothing, overwrites any earlier message. Returns code
 * so that callers can write `return tb_fail(err, TB_EINVAL, ...)`. */
int tb_fail(tb_error *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
