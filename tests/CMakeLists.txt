# Every tests/test_*.c is a unit test linked against the engine library;
# every tests/test_*.sh and tests/test_*.py is a unit test that drives the
# binaries; tests/heavy_*.sh are integration tests (label "heavy"), run once
# without sanitizers. Scripts get TUMBLER (the engine binary), SRC (the source
# tree) and WORK (a scratch folder of their own) in the environment.
file(GLOB C_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${C_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tumbler_engine)
  if(name MATCHES "^test_analysis_")   # the analysis' compute steps (analysis/CMakeLists.txt)
    target_link_libraries(${name} PRIVATE tumbler_analysis_compute)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit ENVIRONMENT "SRC=${CMAKE_SOURCE_DIR};OMP_WAIT_POLICY=passive")
endforeach()

find_program(SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
file(GLOB SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.sh
     ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py ${CMAKE_CURRENT_SOURCE_DIR}/heavy_*.sh)
foreach(script ${SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  get_filename_component(ext ${script} EXT)
  if(ext STREQUAL ".py")
    set(cmd ${SYSTEM_PYTHON} ${script})
  else()
    set(cmd sh ${script})
  endif()
  add_test(NAME ${name} COMMAND ${cmd})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/scratch/${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "TUMBLER=$<TARGET_FILE:tumbler>;SRC=${CMAKE_SOURCE_DIR};WORK=${work};OMP_WAIT_POLICY=passive;HDF5_PLUGIN_PATH=$<TARGET_FILE_DIR:h5zstd_tumbler>")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  if(name MATCHES "^heavy_")
    set_tests_properties(${name} PROPERTIES LABELS heavy)
  else()
    set_tests_properties(${name} PROPERTIES LABELS unit)
  endif()
endforeach()
