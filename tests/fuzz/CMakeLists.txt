# libFuzzer harnesses (clang only): configure with -DLIMBUS_FUZZ=ON, or run
# scripts/fuzz, which builds and runs them. One binary per reader; the
# harness is compiled once and each binary adds a one-line source naming its
# reader (ten compiles of the harness were a tenth of the sanitizer build).
add_library(limbus_fuzz_harness OBJECT fuzz_readers.cc)
target_compile_definitions(limbus_fuzz_harness PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(limbus_fuzz_harness PRIVATE limbus::core PkgConfig::NETCDF)
# The netCDF harness reads from memory through the reader's private entry.
target_include_directories(limbus_fuzz_harness PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
foreach(target metadata scenario observations disk_report target_report points_csv image hrit netcdf seviri_native hsd)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/fuzz_target_${target}.cc)
  file(CONFIGURE OUTPUT ${source} CONTENT "namespace limbus_fuzz {
extern const char* const kTarget;
const char* const kTarget = \"${target}\";
}  // namespace limbus_fuzz
")
  add_executable(limbus_fuzz_${target} ${source} $<TARGET_OBJECTS:limbus_fuzz_harness>)
  target_link_libraries(limbus_fuzz_${target} PRIVATE limbus::core PkgConfig::NETCDF)
  target_link_options(limbus_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
