# The one place where limbus looks for its dependencies (Debian 12 packages).
#   libeigen3-dev 3.4, libopencv-dev 4.6, libgeographiclib-dev 2.1,
#   libceres-dev 2.1, nlohmann-json3-dev, libcli11-dev, libvtk9-dev 9.1,
#   libgtest-dev, libbenchmark-dev, libproj-dev (tests only); libbz2-dev and
#   libnetcdf-dev for the real formats (bzip2 HRIT, GOES-R ABI netCDF);
#   libgmt-dev 6.4 and gmt-gshhg-high for the shorelines of the landmarks.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(BZip2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
# GDAL 3.6 (libgdal-dev) writes the GeoTIFF of a corrected navigation.
pkg_check_modules(GDAL REQUIRED IMPORTED_TARGET gdal)

# GMT 6.4 (libgmt-dev) reads the GSHHG shorelines (gmt-gshhg-high) for the
# landmarks; Debian ships no pkg-config or CMake file for it.
find_path(GMT_INCLUDE_DIR gmt/gmt.h REQUIRED)
find_library(GMT_LIBRARY gmt REQUIRED)
add_library(limbus_gmt INTERFACE IMPORTED)
set_target_properties(limbus_gmt PROPERTIES INTERFACE_LINK_LIBRARIES "${GMT_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${GMT_INCLUDE_DIR}")

# GeographicLib 2.1 on Debian ships a find module, not a config package.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib 2 REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    IMPORTED_LOCATION "${GeographicLib_LIBRARIES}"
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}")
endif()

# The command lines of the app and of the benchmark programs.
find_package(CLI11 2 REQUIRED)

if(LIMBUS_BUILD_APP)
  # Components listed: VTK 9.1's config fails messily without them.
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonColor FiltersSources FiltersGeneral
    ImagingCore ImagingColor IOImage RenderingCore RenderingOpenGL2 RenderingFreeType
    RenderingAnnotation InteractionStyle ChartsCore ViewsContext2D RenderingContext2D
    RenderingContextOpenGL2)
endif()

if(LIMBUS_BUILD_TESTS)
  find_package(GTest REQUIRED)
  pkg_check_modules(PROJ REQUIRED IMPORTED_TARGET proj)
endif()
if(LIMBUS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
