# libFuzzer targets (fuzz/README.md): configure with CC=clang and
# -DTUMBLER_FUZZ=ON; tests/heavy_fuzz.sh builds and runs them.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TUMBLER_FUZZ needs clang (libFuzzer): configure with CC=clang")
endif()

# Sanitizers as tests/heavy_fuzz.sh asks: ASan, UBSan (float-cast-overflow
# named, as clang's "undefined" group may drop it), every report fatal.
set(FUZZ_SANITIZE address,undefined,float-cast-overflow)
set(FUZZ_COMPILE -fsanitize=fuzzer-no-link,${FUZZ_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)

# The engine again, instrumented (the project's own tumbler_engine is not:
# coverage comes from these copies).
add_library(tb_fuzz_engine STATIC ${ENGINE_SOURCES})
target_compile_options(tb_fuzz_engine PRIVATE ${FUZZ_COMPILE})
target_include_directories(tb_fuzz_engine PUBLIC ${TB_ENGINE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(tb_fuzz_engine PRIVATE
  TB_VERSION="${PROJECT_VERSION}" TB_BUILD_FLAGS="${TB_BUILD_FLAGS} fuzz")
target_link_libraries(tb_fuzz_engine PUBLIC OpenMP::OpenMP_C PkgConfig::INIH
  PkgConfig::ZSTD PkgConfig::XXHASH ${HDF5_C_LIBRARIES}
  SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared m)

# The tiny scene the checkpoint and fill targets read their inputs against.
set(FUZZ_SCENE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenes)

function(tb_fuzz_target name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.c ${ARGN})
  target_compile_options(${name} PRIVATE ${FUZZ_COMPILE})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${FUZZ_SANITIZE})
  # memfd_create
  target_compile_definitions(${name} PRIVATE _GNU_SOURCE FUZZ_SCENE_DIR="${FUZZ_SCENE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(TB_FUZZ_TARGETS ${TB_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

tb_fuzz_target(fuzz_scene)
target_link_libraries(fuzz_scene PRIVATE tb_fuzz_engine)
tb_fuzz_target(fuzz_fill)
target_link_libraries(fuzz_fill PRIVATE tb_fuzz_engine)
tb_fuzz_target(fuzz_zstd)
target_link_libraries(fuzz_zstd PRIVATE tb_fuzz_engine)
tb_fuzz_target(fuzz_lammps)
target_link_libraries(fuzz_lammps PRIVATE tb_fuzz_engine)
# the analysis reader: tumbler-analyze's sources, not a library of their own
tb_fuzz_target(fuzz_frames ${CMAKE_SOURCE_DIR}/analysis/frames.c ${CMAKE_SOURCE_DIR}/analysis/axial.c ${CMAKE_SOURCE_DIR}/analysis/record_join.c ${CMAKE_SOURCE_DIR}/analysis/h5_probe.c ${CMAKE_SOURCE_DIR}/engine/io/h5zstd.c)
target_include_directories(fuzz_frames PRIVATE ${CMAKE_SOURCE_DIR}/analysis
                           ${CMAKE_SOURCE_DIR}/engine/io ${HDF5_INCLUDE_DIRS})
target_link_libraries(fuzz_frames PRIVATE PkgConfig::ZSTD ${HDF5_C_LIBRARIES} m)

# The checkpoint reader from a memory image: built as soon as
# engine/io/checkpoint.h declares tb_checkpoint_read_image with this signature.
# Checked by compiling (not linking: the engine is not built yet) on every
# configure, and a change of the header re-runs configure.
include(CheckCSourceCompiles)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/io/checkpoint.h)
unset(TB_HAVE_CHECKPOINT_READ_IMAGE CACHE)
set(CMAKE_REQUIRED_INCLUDES ${TB_ENGINE_DIRS} ${HDF5_INCLUDE_DIRS})
set(CMAKE_REQUIRED_FLAGS "-Werror=incompatible-pointer-types -Werror=implicit-function-declaration")
set(CMAKE_REQUIRED_QUIET ON)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
check_c_source_compiles("
#include <stddef.h>
#include \"checkpoint.h\"
int (*tb_probe)(tb_sim *, const void *, size_t, const char *, const tb_scene *, tb_error *) =
    tb_checkpoint_read_image;
int main(void) { return tb_probe != 0; }" TB_HAVE_CHECKPOINT_READ_IMAGE)
unset(CMAKE_TRY_COMPILE_TARGET_TYPE)
unset(CMAKE_REQUIRED_INCLUDES)
unset(CMAKE_REQUIRED_FLAGS)
if(TB_HAVE_CHECKPOINT_READ_IMAGE)
  tb_fuzz_target(fuzz_checkpoint)
  target_link_libraries(fuzz_checkpoint PRIVATE tb_fuzz_engine)
  message(STATUS "fuzz: tb_checkpoint_read_image found: fuzz_checkpoint is built")
else()
  message(STATUS "fuzz: engine/io/checkpoint.h has no tb_checkpoint_read_image: fuzz_checkpoint is not built")
endif()

# what tests/heavy_fuzz.sh builds and runs
add_custom_target(fuzz_all DEPENDS ${TB_FUZZ_TARGETS})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${TB_FUZZ_TARGETS}\n")
