# The limbus command-line program and its VTK viewer.
find_package(X11 REQUIRED)

# What the program needs of the viewer without VTK: the views' inputs and
# options, the plugins, the layout, the private Xvfb (no VTK header either).
add_library(limbus_viewer_base STATIC
  viewer/builtin_overlays.cc
  viewer/headless.cc
  viewer/layout.cc
  viewer/plugins.cc
  viewer/series_data.cc
  viewer/view_input.cc)
# Xlib's macros (Success, None, Bool...) would break the headers that follow it
# in a unity build (scripts/test builds that way).
set_source_files_properties(viewer/headless.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(limbus_viewer_base PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(limbus_viewer_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(limbus_viewer_base
  PUBLIC limbus::core limbus::plugin_api CLI11::CLI11 nlohmann_json::nlohmann_json X11::X11 ${CMAKE_DL_LIBS}
  PRIVATE limbus_warnings)
# Plugins and the render module next to the executable: <bindir>/../<libdir>/limbus.
target_compile_definitions(limbus_viewer_base PRIVATE LIMBUS_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")

# The scenes and the views that draw them, on VTK: in the render module, and
# as a library for the viewer tests (which build scenes without the program).
add_library(limbus_viewer STATIC
  viewer/disk_scene.cc
  viewer/overlays.cc
  viewer/scene_parts.cc
  viewer/series.cc
  viewer/target_scene.cc
  viewer/viewer.cc)
set_target_properties(limbus_viewer PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(limbus_viewer PUBLIC limbus_viewer_base ${VTK_LIBRARIES} PRIVATE limbus_warnings)

# liblimbus_render.so (viewer/render_module.h), loaded by the program on its
# first view, so that a run that draws nothing loads none of VTK.
add_library(limbus_render MODULE viewer/render_module.cc)
target_include_directories(limbus_render PRIVATE ${PROJECT_BINARY_DIR}/core/generated)
target_link_libraries(limbus_render PRIVATE limbus_viewer limbus_warnings)
set_target_properties(limbus_render PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/limbus
  CXX_VISIBILITY_PRESET hidden
  INSTALL_RPATH "$ORIGIN/..")
vtk_module_autoinit(TARGETS limbus_render limbus_viewer MODULES ${VTK_LIBRARIES})
install(TARGETS limbus_render LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/limbus)

add_executable(limbus
  cli/main.cc
  cli/disk_command.cc
  cli/geo_command.cc
  cli/landmarks_command.cc
  cli/meta_command.cc
  cli/options.cc
  cli/batch_command.cc
  cli/plugins_command.cc
  cli/render_loader.cc
  cli/simulate_command.cc
  cli/targets_command.cc
  cli/version_command.cc
  cli/view_command.cc)
# VTK's headers only (vtkVersionMacros.h for `limbus --version`): the program
# links none of its libraries.
target_include_directories(limbus PRIVATE $<TARGET_PROPERTY:VTK::CommonCore,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(limbus PRIVATE limbus_viewer_base limbus_warnings)
add_dependencies(limbus limbus_render)
install(TARGETS limbus RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
