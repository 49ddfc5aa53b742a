#include "fault.h"

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* 1 when this passage of `name` is the one TUMBLER_FAULT names; mode gets
 * what follows the count ("" for a kill). */
static int fault_due(const char *name, const char **mode)
{
    static int checked = 0;
    static const char *want = NULL, *suffix = "";
    static long remaining = 1;
    if (!checked) {
        checked = 1;
        want = getenv("TUMBLER_FAULT");
        if (want) {
            const char *colon = strchr(want, ':');
            if (colon) {
                char *end;
                remaining = strtol(colon + 1, &end, 10);
                suffix = end;
            }
        }
    }
    if (!want) return 0;
    size_t len = strcspn(want, ":");
    if (strlen(name) != len || strncmp(name, want, len)) return 0;
    if (--remaining != 0) return 0;   /* once only */
    *mode = suffix;
    return 1;
}

int tb_fault_corrupt(const char *name)
{
    const char *mode;
    return fault_due(name, &mode) && !strcmp(mode, ":corrupt");
}

void tb_fault_point(const char *name)
{
    const char *mode;
    if (!fault_due(name, &mode)) return;
    if (!strcmp(mode, ":stop")) {
        raise(SIGSTOP);   /* the test changes the world, then sends SIGCONT */
        return;
    }
    kill(getpid(), SIGKILL);
}
