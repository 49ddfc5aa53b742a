# tumbler-accuracy: the accuracy study's programs (docs/accuracy.md).
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
add_executable(tumbler-accuracy main.c study.c impact.c drum.c plot.c)
target_link_libraries(tumbler-accuracy PRIVATE tumbler_engine PkgConfig::PLPLOT
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)
