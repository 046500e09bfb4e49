cmake_minimum_required(VERSION 3.22)
# C is enabled on purpose: Debian 12's VTK 9.1 config looks for MPI C.
project(limbus VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Earth-disk geo-referencing and target geolocation toolkit")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LIMBUS_BUILD_APP "Build the limbus application (needs VTK)" ON)
option(LIMBUS_BUILD_TESTS "Build the tests (needs GoogleTest, PROJ)" ON)
option(LIMBUS_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" ON)
option(LIMBUS_WERROR "Treat warnings as errors" OFF)
option(LIMBUS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LIMBUS_FUZZ "Build the libFuzzer harnesses (clang; ASan + UBSan)" OFF)
set(LIMBUS_ARCH "" CACHE STRING
    "An instruction set to build for (-march), e.g. x86-64-v3; empty: the compiler's default, which runs on any x86-64")

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(LimbusDependencies)
include(LimbusCompileOptions)

# Shared libraries find each other relative to the executable once installed.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)

add_subdirectory(core)
if(LIMBUS_BUILD_APP)
  add_subdirectory(app)
  add_subdirectory(plugins)
endif()

install(DIRECTORY resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/limbus)

if(LIMBUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LIMBUS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# --- installable package: find_package(limbus) gives limbus::core -----------
include(CMakePackageConfigHelpers)
set(LIMBUS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/limbus)
install(EXPORT limbusTargets NAMESPACE limbus:: DESTINATION ${LIMBUS_CMAKE_DIR})
configure_package_config_file(cmake/limbusConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/limbusConfig.cmake INSTALL_DESTINATION ${LIMBUS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/limbusConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/limbusConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/limbusConfigVersion.cmake
        DESTINATION ${LIMBUS_CMAKE_DIR})
