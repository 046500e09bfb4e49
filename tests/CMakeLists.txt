include(GoogleTest)

add_executable(limbus_core_tests
  conventions_test.cc
  common/normal_equations_test.cc
  common/statistics_test.cc
  disk/correction_estimate_test.cc
  disk/disk_end_to_end_test.cc
  disk/disk_pipeline_test.cc
  disk/outlier_rules_test.cc
  disk/ellipse_fit_test.cc
  disk/segmentation_test.cc
  geometry/conic_test.cc
  geometry/imaging_geometry_test.cc
  geometry/reference_ellipse_test.cc
  geometry/sensor_model_test.cc
  geometry/sun_test.cc
  io/cf_netcdf_test.cc
  io/geotiff_test.cc
  io/goes_netcdf_test.cc
  io/himawari_hsd_test.cc
  io/hrit_test.cc
  io/metadata_test.cc
  io/navigation_out_test.cc
  io/report_io_test.cc
  io/seviri_native_test.cc
  jobs/batch_test.cc
  jobs/disk_job_test.cc
  kernels/kernels_test.cc
  kernels/simd_test.cc
  landmarks/landmarks_test.cc
  landmarks/normal_table_test.cc
  landmarks/real_landmarks_test.cc
  simulation/disk_simulator_test.cc
  simulation/target_simulation_test.cc
  targets/target_geolocation_test.cc)
target_compile_definitions(limbus_core_tests PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# kernels/kernels_test.cc tests the core's private kernels (core/src/kernels/kernels.h).
target_include_directories(limbus_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(limbus_core_tests PRIVATE limbus::core GTest::gtest_main BZip2::BZip2 ${OpenCV_LIBS} PkgConfig::PROJ PkgConfig::NETCDF PkgConfig::GDAL
                      nlohmann_json::nlohmann_json limbus_warnings)
gtest_discover_tests(limbus_core_tests DISCOVERY_MODE PRE_TEST)

if(LIMBUS_BUILD_APP)
  add_executable(limbus_cli_tests cli/cli_test.cc cli/bad_input_cli_test.cc cli/real_files_cli_test.cc)
  target_compile_definitions(limbus_cli_tests PRIVATE LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/test_plugins"
                             LIMBUS_EXE="$<TARGET_FILE:limbus>" $<$<OR:$<BOOL:${LIMBUS_SANITIZE}>,$<BOOL:${LIMBUS_FUZZ}>>:LIMBUS_SANITIZE_BUILD>)
  target_include_directories(limbus_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(limbus_cli_tests PRIVATE limbus::core GTest::gtest_main nlohmann_json::nlohmann_json ${OpenCV_LIBS}
                        PkgConfig::NETCDF limbus_warnings)
  add_dependencies(limbus_cli_tests limbus)
  gtest_discover_tests(limbus_cli_tests DISCOVERY_MODE PRE_TEST)

  # A simulated day through a single-node Slurm the test starts and stops, and
  # through GNU parallel: the merged summaries equal one process's. Skipped
  # (exit 77) where slurm-wlm, munge or parallel are not installed.
  add_test(NAME batch.slurm_array_and_parallel_day
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch/slurm_day_test.sh $<TARGET_FILE:limbus> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/slurm_day)
  set_tests_properties(batch.slurm_array_and_parallel_day PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# The installed package works for a project outside this tree. Not under the
# sanitizers: the consumer is built without them and could not load the core.
if(NOT LIMBUS_SANITIZE AND NOT LIMBUS_FUZZ)
  add_test(NAME install.find_package_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.cmake)
endif()

if(LIMBUS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(LIMBUS_BUILD_APP)
  # Plugins for the loader's tests, in one directory with a file that is not a library.
  set(TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_plugins)
  foreach(name abi_mismatch missing_symbol failing)
    add_library(limbus_test_${name} MODULE plugins/${name}_plugin.c)
    target_link_libraries(limbus_test_${name} PRIVATE limbus::plugin_api)
    set_target_properties(limbus_test_${name} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
                          LIBRARY_OUTPUT_DIRECTORY ${TEST_PLUGIN_DIR})
  endforeach()
  file(WRITE ${TEST_PLUGIN_DIR}/not_a_library.so "This is a text file with a .so name.\n")

  add_executable(limbus_viewer_tests viewer/viewer_test.cc)
  target_compile_definitions(limbus_viewer_tests PRIVATE TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}"
                             LIMBUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             EXAMPLE_PLUGIN_DIR="$<TARGET_FILE_DIR:limbus_example_plugin>")
  add_dependencies(limbus_viewer_tests limbus_test_abi_mismatch limbus_test_missing_symbol limbus_test_failing
                   limbus_example_plugin)
  target_include_directories(limbus_viewer_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(limbus_viewer_tests PRIVATE limbus_viewer GTest::gtest_main limbus_warnings)
  vtk_module_autoinit(TARGETS limbus_viewer_tests MODULES ${VTK_LIBRARIES})
  gtest_discover_tests(limbus_viewer_tests DISCOVERY_MODE PRE_TEST)
endif()

# limbus's readers against satpy's on the real files (tests/satpy/): pixel
# values equal, lon/lat within 1e-6 deg or the difference docs/formats.md
# decides. Debian's python3 (satpy is a Debian package); skipped (77) without satpy.
add_executable(limbus_dump_navigation satpy/dump_navigation.cc)
add_executable(limbus_write_hsd_files satpy/write_hsd_files.cc)
target_include_directories(limbus_write_hsd_files PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(limbus_dump_navigation PRIVATE limbus::core nlohmann_json::nlohmann_json limbus_warnings)
add_test(NAME satpy.readers_agree_with_satpy
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/satpy/compare_with_satpy.py
                 $<TARGET_FILE:limbus_dump_navigation> ${CMAKE_CURRENT_SOURCE_DIR}/data/realdata
                 ${CMAKE_CURRENT_BINARY_DIR}/satpy_compare $<TARGET_FILE:limbus_write_hsd_files>)
set_tests_properties(satpy.readers_agree_with_satpy PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# The navigation out (limbus meta/disk --area, --corrected-meta) against
# pyresample's get_lonlats() and PROJ; skipped (77) without pyresample.
add_test(NAME pyresample.area_matches_navigation
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/satpy/area_matches_navigation.py $<TARGET_FILE:limbus>
                 $<TARGET_FILE:limbus_dump_navigation> ${CMAKE_CURRENT_SOURCE_DIR}/data/realdata
                 ${CMAKE_CURRENT_BINARY_DIR}/area_compare)
set_tests_properties(pyresample.area_matches_navigation PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
