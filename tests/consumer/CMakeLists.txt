# A project outside limbus's tree that uses the installed package, as another
# tool would: find_package(limbus) and the target limbus::core.
cmake_minimum_required(VERSION 3.22)
project(limbus_consumer LANGUAGES C CXX)
find_package(limbus 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE limbus::core)
