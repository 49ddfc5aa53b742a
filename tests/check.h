/* A minimal test harness: CHECK records a failure with its line and goes on;
 * a test's main returns check_report(), non-zero if anything failed. */
#ifndef TB_CHECK_H
#define TB_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_failures = 0;
static int check_count = 0;

#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        check_count++;                                                        \
        if (!(cond)) {                                                        \
            check_failures++;                                                 \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__,  \
                    #cond);                                                   \
            fprintf(stderr, __VA_ARGS__);                                     \
            fputc('\n', stderr);                                              \
        }                                                                     \
    } while (0)

/* |a - b| <= tol * |b| (relative), printing both on failure */
#define CHECK_REL(a, b, tol)                                                  \
    CHECK(fabs((a) - (b)) <= (tol) * fabs(b), "%s = %.12g, expected %.12g (rel tol %g)", \
          #a, (double)(a), (double)(b), (double)(tol))

#define CHECK_ABS(a, b, tol)                                                  \
    CHECK(fabs((a) - (b)) <= (tol), "%s = %.12g, expected %.12g (abs tol %g)", \
          #a, (double)(a), (double)(b), (double)(tol))

static inline int check_report(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    return check_failures ? 1 : 0;
}

#endif
