# libFuzzer harnesses (clang only): configure with -DLIMBUS_FUZZ=ON, or run
# scripts/fuzz, which builds and runs them. One binary per reader.
foreach(target metadata scenario observations disk_report target_report points_csv image hrit netcdf seviri_native)
  add_executable(limbus_fuzz_${target} fuzz_readers.cc)
  target_compile_definitions(limbus_fuzz_${target} PRIVATE LIMBUS_FUZZ_TARGET="${target}"
                             LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(limbus_fuzz_${target} PRIVATE limbus::core PkgConfig::NETCDF)
  target_link_options(limbus_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  # The netCDF harness reads from memory through the reader's private entry.
  target_include_directories(limbus_fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
endforeach()
