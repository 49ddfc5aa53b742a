cmake_minimum_required(VERSION 3.18)
project(tumbler VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Portable, deterministic floating point: no FMA contraction, no -march=native
# by default, so a run continues bit-identically on any x86-64 machine.
option(TUMBLER_NATIVE "Build for this CPU (-march=native); results may differ from the portable build" OFF)
option(TUMBLER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TUMBLER_FUZZ "Also build the libFuzzer targets of fuzz/ (needs CC=clang)" OFF)

add_compile_options(-Wall -Wextra -Werror -ffp-contract=off -fno-math-errno)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(TUMBLER_NATIVE)
  add_compile_options(-march=native)
endif()
if(TUMBLER_SANITIZE)
  # float-cast-overflow is not part of gcc's -fsanitize=undefined: a double
  # converted to an integer it does not fit (a step, a cell index) must fail
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_package(OpenMP REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_package(HDF5 REQUIRED COMPONENTS C)
# ARKODE (ERKStep), the reference integrator: Debian libsundials-dev 6.4
find_package(SUNDIALS 6.4 REQUIRED CONFIG)

# What a checkpoint records about the build that wrote it.
string(TOUPPER "${CMAKE_BUILD_TYPE}" TB_BT)
set(TB_BUILD_FLAGS "${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${TB_BT}} -ffp-contract=off -fno-math-errno")
if(TUMBLER_NATIVE)
  string(APPEND TB_BUILD_FLAGS " -march=native")
endif()
if(TUMBLER_SANITIZE)
  string(APPEND TB_BUILD_FLAGS " -fsanitize=address,undefined,float-cast-overflow")
endif()

# engine/: the command line and an invocation; physics/ (contact law,
# boundaries, integrators, neighbours), state/ (the state struct and its
# table, scene, fill), io/ (checkpoints, output, formats): README "Layout"
set(TB_ENGINE_DIRS ${CMAKE_SOURCE_DIR}/engine ${CMAKE_SOURCE_DIR}/engine/physics
    ${CMAKE_SOURCE_DIR}/engine/state ${CMAKE_SOURCE_DIR}/engine/io)
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/*.c
     ${CMAKE_SOURCE_DIR}/engine/physics/*.c ${CMAKE_SOURCE_DIR}/engine/state/*.c
     ${CMAKE_SOURCE_DIR}/engine/io/*.c)
list(REMOVE_ITEM ENGINE_SOURCES ${CMAKE_SOURCE_DIR}/engine/main.c
     ${CMAKE_SOURCE_DIR}/engine/io/h5zstd_plugin.c)
add_library(tumbler_engine STATIC ${ENGINE_SOURCES})
# The lane kernel's selects compute both sides; without this GCC keeps them
# as branches (FP traps) and does not vectorise below AVX-512. No value
# changes: it permits no reassociation, contraction or reciprocal.
set_source_files_properties(${CMAKE_SOURCE_DIR}/engine/physics/pair_lanes.c PROPERTIES
  COMPILE_OPTIONS -fno-trapping-math)
target_include_directories(tumbler_engine PUBLIC ${TB_ENGINE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(tumbler_engine PRIVATE
  TB_VERSION="${PROJECT_VERSION}" TB_BUILD_FLAGS="${TB_BUILD_FLAGS}")
target_link_libraries(tumbler_engine PUBLIC OpenMP::OpenMP_C PkgConfig::INIH
  PkgConfig::ZSTD PkgConfig::XXHASH ${HDF5_C_LIBRARIES}
  SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared m)

# The build's identity for --version and the JSON records (docs/cli.md):
# the project version and the git commit, re-read at every build
find_package(Git QUIET)
set(TB_BUILD_INFO_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(tb_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${TB_BUILD_INFO_DIR}/tb_build_info.h
          -DVERSION=${PROJECT_VERSION} -DGIT=${GIT_EXECUTABLE} -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${TB_BUILD_INFO_DIR}/tb_build_info.h VERBATIM)

add_executable(tumbler ${CMAKE_SOURCE_DIR}/engine/main.c)
target_link_libraries(tumbler PRIVATE tumbler_engine)
add_dependencies(tumbler tb_build_info)
target_include_directories(tumbler PRIVATE ${TB_BUILD_INFO_DIR})
install(PROGRAMS $<TARGET_FILE:tumbler> workflow/tumbler-chain DESTINATION bin)  # side by side: docs/workflow.md

# The zstd filter as an HDF5 plugin, for h5py and other readers:
# HDF5_PLUGIN_PATH=build/hdf5-plugins
add_library(h5zstd_tumbler MODULE ${CMAKE_SOURCE_DIR}/engine/io/h5zstd.c
            ${CMAKE_SOURCE_DIR}/engine/io/h5zstd_plugin.c)
target_include_directories(h5zstd_tumbler PRIVATE ${CMAKE_SOURCE_DIR}/engine/io ${HDF5_INCLUDE_DIRS})
# set_local calls HDF5: link the same libhdf5 the host (h5py) has loaded
target_link_libraries(h5zstd_tumbler PRIVATE PkgConfig::ZSTD ${HDF5_C_LIBRARIES})
set_target_properties(h5zstd_tumbler PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/hdf5-plugins)
# it is loaded into other programs (python), which have no sanitizer runtime
target_compile_options(h5zstd_tumbler PRIVATE -fno-sanitize=all)
target_link_options(h5zstd_tumbler PRIVATE -fno-sanitize=all)
# `cmake --install build --component hdf5-plugin` (scripts/demo runs it)
# puts the plugin where libhdf5 looks with no HDF5_PLUGIN_PATH: Debian builds
# its serial libhdf5 with H5PL_DEFAULT_PLUGINDIR = <the folder of the
# libhdf5.so CMake links>/plugins (/usr/lib/x86_64-linux-gnu/hdf5/serial/plugins
# on Debian 12). Another HDF5 build: set TUMBLER_HDF5_PLUGIN_DIR.
set(tb_hdf5_libdir "")
foreach(lib ${HDF5_C_LIBRARIES})
  get_filename_component(lib_name "${lib}" NAME)
  if(lib_name MATCHES "^libhdf5(_serial)?\\.(so|a)" AND NOT tb_hdf5_libdir)
    get_filename_component(tb_hdf5_libdir "${lib}" DIRECTORY)
  endif()
endforeach()
if(tb_hdf5_libdir)
  set(tb_plugin_dir_default "${tb_hdf5_libdir}/plugins")
else()
  set(tb_plugin_dir_default "/usr/local/hdf5/lib/plugin")  # upstream HDF5's default
endif()
set(TUMBLER_HDF5_PLUGIN_DIR "${tb_plugin_dir_default}" CACHE PATH
    "folder libhdf5 searches for filter plugins by default (H5PL_DEFAULT_PLUGINDIR)")
install(TARGETS h5zstd_tumbler LIBRARY DESTINATION "${TUMBLER_HDF5_PLUGIN_DIR}"
        COMPONENT hdf5-plugin)
# Debian's MPI builds of libhdf5 sit beside the serial one and each searches
# its own <flavour>/plugins (ParaView links libhdf5_openmpi: without a copy
# there it shows every particle at the origin). The plugin reads through
# either: decoding calls no HDF5 function.
set(tb_extra_plugin_dirs "")
if(tb_hdf5_libdir MATCHES "/hdf5/serial$")
  get_filename_component(tb_hdf5_flavours "${tb_hdf5_libdir}" DIRECTORY)
  foreach(flavour openmpi mpich)
    if(IS_DIRECTORY "${tb_hdf5_flavours}/${flavour}")
      list(APPEND tb_extra_plugin_dirs "${tb_hdf5_flavours}/${flavour}/plugins")
    endif()
  endforeach()
endif()
set(TUMBLER_HDF5_EXTRA_PLUGIN_DIRS "${tb_extra_plugin_dirs}" CACHE STRING
    "further folders other libhdf5 builds search (Debian's MPI flavours present at configure time)")
foreach(dir ${TUMBLER_HDF5_EXTRA_PLUGIN_DIRS})
  install(TARGETS h5zstd_tumbler LIBRARY DESTINATION "${dir}" COMPONENT hdf5-plugin)
endforeach()

add_subdirectory(analysis)
add_subdirectory(bench/accuracy)
add_subdirectory(bench/kernel)
enable_testing()
add_subdirectory(tests)
if(TUMBLER_FUZZ)
  add_subdirectory(fuzz)
endif()
