# limbus::core -- the geometry library. No VTK, no display.
configure_file(src/limbus_config.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/limbus_config.h @ONLY)

add_library(limbus_core SHARED
  src/conic.cc
  src/disk_pipeline.cc
  src/disk_simulator.cc
  src/ellipse_fit.cc
  src/ellipsoid.cc
  src/imaging_geometry.cc
  src/metadata.cc
  src/reference_ellipse.cc
  src/satellite.cc
  src/sensor_model.cc
  src/sun.cc
  src/target_geolocation.cc
  src/target_observations.cc
  src/target_simulation.cc
  src/utc_time.cc
  src/version.cc
)
add_library(limbus::core ALIAS limbus_core)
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
  PUBLIC Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE Ceres::ceres GeographicLib::GeographicLib nlohmann_json::nlohmann_json
          $<BUILD_INTERFACE:limbus_warnings>)

install(TARGETS limbus_core EXPORT limbusTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/limbus DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
