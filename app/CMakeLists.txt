# The limbus command-line program and its VTK viewer.
find_package(X11 REQUIRED)

# The viewer as a library, so the tests can build scenes without the program.
add_library(limbus_viewer STATIC
  src/builtin_overlays.cc
  src/disk_scene.cc
  src/overlays.cc
  src/plugins.cc
  src/scene_parts.cc
  src/target_scene.cc
  src/headless.cc
  src/viewer.cc)
target_include_directories(limbus_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(limbus_viewer
  PUBLIC limbus::core limbus::plugin_api ${VTK_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json X11::X11 ${CMAKE_DL_LIBS}
  PRIVATE limbus_warnings)
# Plugins next to the executable: <bindir>/../<libdir>/limbus/plugins.
target_compile_definitions(limbus_viewer PRIVATE LIMBUS_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")

add_executable(limbus
  src/main.cc
  src/disk_command.cc
  src/geo_command.cc
  src/plugins_command.cc
  src/simulate_command.cc
  src/targets_command.cc
  src/version_command.cc
  src/view_command.cc)
target_link_libraries(limbus PRIVATE limbus_viewer limbus_warnings)
vtk_module_autoinit(TARGETS limbus limbus_viewer MODULES ${VTK_LIBRARIES})
install(TARGETS limbus RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
