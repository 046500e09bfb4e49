# Benchmarks (not tests): run by hand, figures go to the issues' closing notes.
add_executable(limbus_bench_simulator simulator_bench.cc)
target_compile_definitions(limbus_bench_simulator PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(limbus_bench_simulator PRIVATE limbus::core benchmark::benchmark limbus_warnings)
