cmake_minimum_required(VERSION 3.25)
project(bimodal VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Bimodal localization: cellular RSS and a photo, fused by a particle filter")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BIMODAL_WERROR "Treat compiler warnings as errors" OFF)
option(BIMODAL_BUILD_TESTS "Build the tests" ON)
option(BIMODAL_BUILD_BENCHMARKS "Build the benchmarks in tools/" ON)
option(BIMODAL_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang; the asan preset)" OFF)
if(DEFINED ENV{BIMODAL_DATA})
  set(_bimodal_data_default "$ENV{BIMODAL_DATA}")
else()
  set(_bimodal_data_default "${PROJECT_SOURCE_DIR}/../shared/data")
endif()
set(BIMODAL_DATA_DIR "${_bimodal_data_default}" CACHE PATH
    "Real test data (vision/, radio/); tests labelled realdata read it, overridable by BIMODAL_DATA")

include(cmake/BimodalTargets.cmake)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d videoio flann)
find_package(Ceres 2.1 REQUIRED)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
# PCL: only common and io, used by one source file (shared/map/pcd_export.cc).
find_package(PCL 1.13 REQUIRED COMPONENTS common io)

configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/shared/util/version.h @ONLY)

add_subdirectory(shared)
add_subdirectory(mapper)
add_subdirectory(localizer)
add_subdirectory(tools)

if(BIMODAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest 1.12 REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
