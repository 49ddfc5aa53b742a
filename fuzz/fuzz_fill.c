/* The fill CSV reader (engine/state/fill.c) on arbitrary bytes: each input is the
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
        /* what an accepted file must give (fill.h): a non-empty drum of
         * known species, finite positive diameters, finite velocities and
         * spins, centres inside the drum (to rounding: hypot is not the
         * reader's sqrt of a sum) */
        if (s.n <= 0) abort();
        for (int64_t p = 0; p < s.n; p++) {
            if (s.id[p] != p || s.species[p] < 0 || s.species[p] >= scene.nspecies) abort();
            if (!(s.diameter[p] > 0) || !isfinite(s.diameter[p])) abort();
            const tb_vec3 *v[3] = {&s.pos[p], &s.vel[p], &s.omega[p]};
            for (int k = 0; k < 3; k++)
                if (!isfinite(v[k]->x) || !isfinite(v[k]->y) || !isfinite(v[k]->z)) abort();
            double rho = hypot(s.pos[p].x, s.pos[p].y);
            if (!(rho <= 0.5 * scene.diameter * (1 + 1e-12)) || !(s.pos[p].z >= 0) ||
                !(s.pos[p].z <= scene.length))
                abort();
        }
        tb_sim_free(&s);
    } else {
        fuzz_say("fuzz_fill", err.msg);
    }
    close(fd);
    return 0;
}
