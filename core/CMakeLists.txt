# limbus::core -- the geometry library. No VTK, no display.
configure_file(src/limbus_config.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/limbus_config.h @ONLY)

add_library(limbus_core SHARED
  src/geometry/conic.cc
  src/geometry/ellipsoid.cc
  src/geometry/imaging_geometry.cc
  src/geometry/reference_ellipse.cc
  src/geometry/satellite.cc
  src/geometry/sensor_model.cc
  src/geometry/sun.cc
  src/geometry/utc_time.cc
  src/kernels/kernels.cc
  src/kernels/kernels_portable.cc
  src/common/normal_equations.cc
  src/common/statistics.cc
  src/disk/segmentation.cc
  src/disk/limb_edge_points.cc
  src/disk/outlier_rules.cc
  src/disk/result_quality.cc
  src/disk/ellipse_fit.cc
  src/disk/correction_estimate.cc
  src/disk/corrections.cc
  src/disk/disk_pipeline.cc
  src/disk/disk_pipeline_options.cc
  src/disk/correction_stage.cc
  src/targets/target_geolocation.cc
  src/landmarks/shoreline_chips.cc
  src/landmarks/landmark_solution.cc
  src/jobs/disk_job.cc
  src/jobs/landmark_job.cc
  src/jobs/report_series.cc
  src/jobs/batch.cc
  src/io/disk_report.cc
  src/io/goes_netcdf.cc
  src/io/seviri_native.cc
  src/io/hrit.cc
  src/io/bzip2.cc
  src/io/himawari_hsd.cc
  src/io/hrit_image.cc
  src/common/modules.cc
  src/io/image_codecs.cc
  src/io/image_file.cc
  src/io/image_input.cc
  src/io/limits.cc
  src/io/metadata.cc
  src/io/navigation_out.cc
  src/io/geotiff.cc
  src/io/cf_netcdf.cc
  src/io/output_files.cc
  src/io/shorelines.cc
  src/io/netcdf_thread.cc
  src/io/landmark_files.cc
  src/io/target_observations.cc
  src/simulation/disk_series.cc
  src/simulation/disk_simulator.cc
  src/simulation/earth_surface.cc
  src/simulation/land_scene.cc
  src/simulation/target_simulation.cc
  src/simulation/target_simulation_report.cc
  src/version.cc
)
add_library(limbus::core ALIAS limbus_core)
# The kernels' vector levels (src/kernels/kernels.h): SSE2 and AVX2 on x86-64
# with GCC or clang, the AVX2 file alone built for AVX2 (without FMA: the same
# bits as the other levels), each with the fused multiply-adds off.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/kernels/kernels_portable.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    target_sources(limbus_core PRIVATE src/kernels/kernels_sse2.cc src/kernels/kernels_avx2.cc)
    set_source_files_properties(src/kernels/kernels_sse2.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
    set_source_files_properties(src/kernels/kernels_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma;-ffp-contract=off")
    target_compile_definitions(limbus_core PRIVATE LIMBUS_KERNELS_SSE2=1 LIMBUS_KERNELS_AVX2=1)
  endif()
endif()
set_target_properties(limbus_core PROPERTIES
  EXPORT_NAME core
  OUTPUT_NAME limbus_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  CXX_VISIBILITY_PRESET default)
target_compile_features(limbus_core PUBLIC cxx_std_20)
target_include_directories(limbus_core
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/src
    ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Ceres 2.1 on Debian is a static archive: it is linked into this one shared
# library only, privately, so nothing downstream links it a second time.
target_link_libraries(limbus_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE Ceres::ceres GeographicLib::GeographicLib nlohmann_json::nlohmann_json BZip2::BZip2 PkgConfig::NETCDF PkgConfig::GDAL limbus_gmt
          ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:limbus_warnings>)

# OpenCV's image codecs in a module of their own, loaded by the core on the
# first PNG, TIFF or JPEG (src/io/image_codecs.h: Debian's imgcodecs brings 140
# shared libraries with it). Beside liblimbus_core, where the core looks.
add_library(limbus_codecs MODULE src/io/image_codecs_module.cc)
target_include_directories(limbus_codecs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(limbus_codecs PRIVATE opencv_core opencv_imgcodecs limbus_warnings)
set_target_properties(limbus_codecs PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden)
add_dependencies(limbus_core limbus_codecs)

install(TARGETS limbus_codecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS limbus_core EXPORT limbusTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/limbus DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
