# tumbler-analyze: reads a run's output (or any H5MD file), writes PNG + CSV
# products (docs/analysis.md). It shares only the zstd filter with the engine.
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
# Sphere images (render.c) are written with libpng (libpng-dev, which
# libplplot-dev already pulls in through freetype).
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
# report reads the engine's `info --json` record (docs/json.md) with jansson
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)

# The products' compute steps: plain arrays in, results out, no I/O, no
# PLplot or HDF5, so that tests/test_analysis_*.c can link them alone.
add_library(tumbler_analysis_compute STATIC axial.c compute_profiles.c compute_radial.c compute_render.c)
target_include_directories(tumbler_analysis_compute PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# slab_volume.h: the axial-profile arithmetic, the engine's own (one definition)
target_include_directories(tumbler_analysis_compute PRIVATE ${CMAKE_SOURCE_DIR}/engine/io)
target_link_libraries(tumbler_analysis_compute PUBLIC m)

add_executable(tumbler-analyze main.c products.c report_plan.c frames.c h5_probe.c record_join.c palette.c plot.c spacetime.c profiles.c radial.c
               render.c render_ruler.c render_cmd.c band_track.c bands.c merge.c
               surface.c health.c report.c report_run.c report_html.c report_units.c version.c
               ${CMAKE_SOURCE_DIR}/engine/io/h5zstd.c)
target_include_directories(tumbler-analyze PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_SOURCE_DIR}/engine/io ${CMAKE_SOURCE_DIR}/engine/physics ${HDF5_INCLUDE_DIRS})
target_link_libraries(tumbler-analyze PRIVATE tumbler_analysis_compute PkgConfig::PLPLOT PkgConfig::LIBPNG PkgConfig::ZSTD
                      PkgConfig::JANSSON ${HDF5_C_LIBRARIES} m)
# --version: the build's identity (cmake/build_info.cmake)
add_dependencies(tumbler-analyze tb_build_info)
target_include_directories(tumbler-analyze PRIVATE ${TB_BUILD_INFO_DIR})
install(PROGRAMS $<TARGET_FILE:tumbler-analyze> DESTINATION bin)

# Its tests are tests/test_analyze*.py, picked up by tests/CMakeLists.txt;
# they find this binary as $(dirname $TUMBLER)/analysis/tumbler-analyze.
# tests/test_analysis_*.c (unit tests of the compute steps) link
# tumbler_analysis_compute.
