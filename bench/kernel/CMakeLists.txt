# The kernel limit of issue 7 (docs/performance.md): not a test, a benchmark.
add_executable(tumbler-kernel-rate kernel_rate.c)
target_link_libraries(tumbler-kernel-rate PRIVATE tumbler_engine)
