/* The scene parser (engine/state/scene.c) on arbitrary bytes, through
 * tb_scene_load exactly as `tumbler init` calls it. A scene it accepts is
 * used as the engine uses it: its time scales and physics hash. */
#include <hdf5.h>

#include "fuzz_common.h"
#include "scene.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_quiet_stderr();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0) return 0;
    static tb_scene sc;   /* 8 KiB of paths: off the stack */
    tb_error err;
    if (tb_scene_load(path, &sc, &err) == TB_OK) {
        char hex[33];
        tb_scene_physics_hash(&sc, hex);
        volatile double t = tb_scene_contact_time(&sc) + tb_scene_auto_dt(&sc);
        (void)t;
    } else {
        fuzz_say("fuzz_scene", err.msg);
    }
    close(fd);
    return 0;
}
