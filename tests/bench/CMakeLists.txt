# Benchmarks (not tests): run by hand, figures go to the issues' closing notes.
add_executable(limbus_bench_simulator simulator_bench.cc)
target_compile_definitions(limbus_bench_simulator PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(limbus_bench_simulator PRIVATE limbus::core benchmark::benchmark limbus_warnings)

# The Monte Carlo accuracy program for the disk method (not a test; minutes).
add_executable(limbus_disk_monte_carlo disk_monte_carlo.cc)
target_compile_definitions(limbus_disk_monte_carlo PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(limbus_disk_monte_carlo PRIVATE limbus::core nlohmann_json::nlohmann_json CLI11::CLI11
                      limbus_warnings)

add_executable(limbus_bench_pipeline pipeline_bench.cc)
target_compile_definitions(limbus_bench_pipeline PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(limbus_bench_pipeline PRIVATE limbus::core benchmark::benchmark ${OpenCV_LIBS} limbus_warnings)

add_executable(limbus_bench_landmarks landmarks_bench.cc)
target_compile_definitions(limbus_bench_landmarks PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(limbus_bench_landmarks PRIVATE limbus::core benchmark::benchmark ${OpenCV_LIBS} limbus_warnings)

add_executable(limbus_bench_targets targets_bench.cc)
target_link_libraries(limbus_bench_targets PRIVATE limbus::core benchmark::benchmark limbus_warnings)

add_executable(limbus_bench_readers readers_bench.cc)
target_compile_definitions(limbus_bench_readers PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(limbus_bench_readers PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(limbus_bench_readers PRIVATE limbus::core benchmark::benchmark ${OpenCV_LIBS} PkgConfig::NETCDF
                      limbus_warnings)

if(LIMBUS_BUILD_APP)
  # limbus batch end to end on a simulated day, 1 and 2 threads (a program; minutes the first time).
  add_executable(limbus_bench_batch batch_throughput.cc)
  target_compile_definitions(limbus_bench_batch PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LIMBUS_EXE="$<TARGET_FILE:limbus>")
  target_link_libraries(limbus_bench_batch PRIVATE CLI11::CLI11 limbus_warnings)
  add_dependencies(limbus_bench_batch limbus)
endif()
