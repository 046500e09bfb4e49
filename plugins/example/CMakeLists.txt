# The example plugin, built on its own against an installed limbus (the
# template to copy), or as part of limbus's own build.
cmake_minimum_required(VERSION 3.22)
project(limbus_example_plugin LANGUAGES C)
if(NOT TARGET limbus::plugin_api)
  find_package(limbus 0.1 REQUIRED)
endif()
add_library(limbus_example_plugin MODULE example_plugin.c)
target_link_libraries(limbus_example_plugin PRIVATE limbus::plugin_api m)
set_target_properties(limbus_example_plugin PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
