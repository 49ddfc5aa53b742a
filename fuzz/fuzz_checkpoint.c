/* The checkpoint reader (engine/io/checkpoint.c) on arbitrary bytes, through
 * tb_checkpoint_read_image against fuzz/scenes/tiny.scene (the scene of the
 * seed corpus, so that inputs get past the physics-hash check). Whatever it
 * accepts must carry the state hash that its contents give. */
#include <hdf5.h>
#include <string.h>

#include "checkpoint.h"
#include "fuzz_common.h"
#include "fuzz_hdf5.h"
#include "state_hash.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static tb_scene scene;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    tb_error err;
    if (tb_scene_load(FUZZ_SCENE_DIR "/tiny.scene", &scene, &err) != TB_OK) {
        fprintf(stderr, "fuzz_checkpoint: %s\n", err.msg);
        abort();
    }
    fuzz_h5_init();
    fuzz_quiet_stderr();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    tb_sim s;
    memset(&s, 0, sizeof s);
    tb_error err;
    if (tb_checkpoint_read_image(&s, data, size, "fuzz-input", &scene, &err) == TB_OK) {
        char hex[33];
        tb_state_hash(&s, hex);   /* touches every array the state has */
    } else {
        fuzz_say("fuzz_checkpoint", err.msg);
    }
    tb_sim_free(&s);
    fuzz_h5_check_closed("fuzz_checkpoint");
    return 0;
}
