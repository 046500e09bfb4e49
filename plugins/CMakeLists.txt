# Loadable overlays and analyses behind a versioned C entry point
# (include/limbus/plugin_api.h). The interface is a header-only target,
# installed with the package as limbus::plugin_api.
add_library(limbus_plugin_api INTERFACE)
add_library(limbus::plugin_api ALIAS limbus_plugin_api)
set_target_properties(limbus_plugin_api PROPERTIES EXPORT_NAME plugin_api)
target_include_directories(limbus_plugin_api INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS limbus_plugin_api EXPORT limbusTargets)
install(FILES include/limbus/plugin_api.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/limbus)
# The example plugin, built here where the app looks next to itself
# (<bindir>/../<libdir>/limbus/plugins: the same place in the build tree as
# in an install). It is a template, so it is installed as source
# (share/limbus/plugin-example), not as a plugin every install would load.
add_subdirectory(example)
set_target_properties(limbus_example_plugin PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/limbus/plugins)
install(DIRECTORY example/ DESTINATION ${CMAKE_INSTALL_DATADIR}/limbus/plugin-example)
