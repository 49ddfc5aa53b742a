/* The fill CSV reader (engine/fill.c) on arbitrary bytes: each input is the
 * particles file of fuzz/scenes/fill.scene, read by tb_fill as `tumbler
 * init` reads it. An accepted fill is checked for what tb_fill promises. */
#include <math.h>
#include <string.h>

#include "fill.h"
#include "fuzz_common.h"
#include "scene.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static tb_scene scene;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    tb_error err;
    if (tb_scene_load(FUZZ_SCENE_DIR "/fill.scene", &scene, &err) != TB_OK) {
        fprintf(stderr, "fuzz_fill: %s\n", err.msg);
        abort();
    }
    fuzz_quiet_stderr();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0) return 0;
    snprintf(scene.particles_csv, sizeof scene.particles_csv, "%s", path);
    tb_sim s;
    memset(&s, 0, sizeof s);
    tb_error err;
    if (tb_fill(&s, &scene, &err) == TB_OK) {
        /* what an accepted file must give: a non-empty drum of known
         * species, finite positive diameters, centres inside the drum */
        if (s.n <= 0) abort();
        for (int64_t p = 0; p < s.n; p++) {
            if (s.species[p] < 0 || s.species[p] >= scene.nspecies) abort();
            if (!(s.diameter[p] > 0) || !isfinite(s.diameter[p]) || !(s.mass[p] > 0)) abort();
            double rho = hypot(s.pos[p].x, s.pos[p].y);
            if (!(rho <= 0.5 * scene.diameter) || !(s.pos[p].z >= 0) || !(s.pos[p].z <= scene.length)) abort();
        }
        tb_sim_free(&s);
    } else {
        fuzz_say("fuzz_fill", err.msg);
    }
    close(fd);
    return 0;
}
