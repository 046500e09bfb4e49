# The limbus command-line program and its VTK viewer.
find_package(X11 REQUIRED)

# The viewer as a library, so the tests can build scenes without the program.
add_library(limbus_viewer STATIC
  viewer/builtin_overlays.cc
  viewer/disk_scene.cc
  viewer/layout.cc
  viewer/series.cc
  viewer/overlays.cc
  viewer/plugins.cc
  viewer/scene_parts.cc
  viewer/target_scene.cc
  viewer/headless.cc
  viewer/viewer.cc)
# Xlib's macros (Success, None, Bool...) would break the headers that follow it
# in a unity build (scripts/test builds that way).
set_source_files_properties(viewer/headless.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(limbus_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(limbus_viewer
  PUBLIC limbus::core limbus::plugin_api ${VTK_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json X11::X11 ${CMAKE_DL_LIBS}
  PRIVATE limbus_warnings)
# Plugins next to the executable: <bindir>/../<libdir>/limbus/plugins.
target_compile_definitions(limbus_viewer PRIVATE LIMBUS_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")

add_executable(limbus
  cli/main.cc
  cli/disk_command.cc
  cli/geo_command.cc
  cli/meta_command.cc
  cli/options.cc
  cli/batch_command.cc
  cli/plugins_command.cc
  cli/simulate_command.cc
  cli/targets_command.cc
  cli/version_command.cc
  cli/view_command.cc)
target_link_libraries(limbus PRIVATE limbus_viewer limbus_warnings)
vtk_module_autoinit(TARGETS limbus limbus_viewer MODULES ${VTK_LIBRARIES})
install(TARGETS limbus RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
