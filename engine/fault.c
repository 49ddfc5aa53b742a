#include "fault.h"

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void tb_fault_point(const char *name)
{
    static int checked = 0;
    static const char *want = NULL;
    static long remaining = 1;
    if (!checked) {
        checked = 1;
        want = getenv("TUMBLER_FAULT");
        if (want) {
            const char *colon = strchr(want, ':');
            if (colon) remaining = strtol(colon + 1, NULL, 10);
        }
    }
    if (!want) return;
    size_t len = strcspn(want, ":");
    if (strlen(name) != len || strncmp(name, want, len)) return;
    if (--remaining > 0) return;
    kill(getpid(), SIGKILL);
}
