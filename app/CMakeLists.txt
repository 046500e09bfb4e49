# The limbus command-line program (and, later, the VTK viewer).
add_executable(limbus
  src/main.cc
  src/disk_command.cc
  src/geo_command.cc
  src/simulate_command.cc
  src/version_command.cc)
target_link_libraries(limbus PRIVATE limbus::core CLI11::CLI11 nlohmann_json::nlohmann_json
                      VTK::CommonCore limbus_warnings)
install(TARGETS limbus RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
