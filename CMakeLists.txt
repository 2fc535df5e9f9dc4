cmake_minimum_required(VERSION 3.22)
project(noisevo VERSION 0.1.0 LANGUAGES CXX)

# noisevo: a simulation and test bench for the noise models of feature-based stereo visual odometry.
# Layers (each folder one library, each may use only the ones above it):
#   estimators/geometry -> noisevo::geometry    (Eigen)
#   estimators          -> noisevo::estimators  (geometry, Ceres)
#   sim                 -> noisevo::sim         (geometry)
#   tools/io            -> noisevo_io           (files and scenario YAML; yaml-cpp, nlohmann-json)
#   tools               -> the noisevo program  (CLI11)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# ccache (Debian's ccache, installed by scripts/setup.sh) when present: rebuilds of an unchanged file, in another
# build folder of the same checkout or after a mutation is undone (scripts/mutation_check.sh), come from its cache.
find_program(NOISEVO_CCACHE ccache)
if(NOISEVO_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${NOISEVO_CCACHE}")
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NOISEVO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NOISEVO_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(NOISEVO_WERROR "Treat warnings as errors" OFF)
option(NOISEVO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NOISEVO_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; preset fuzz)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math: quantiles and special functions

include(GNUInstallDirs)

# No floating-point contraction (FMA) anywhere: GCC contracts C++ by default when it optimises for a target with FMA
# (the x86-64-v3 clone of the residual kernel) and never at -O0, so the release and the debug builds would differ in
# the last bit (tests/determinism_test.sh requires the same bytes).
add_compile_options(-ffp-contract=off)

# Warnings for our own targets only.
add_library(noisevo_warnings INTERFACE)
# -Wno-restrict: GCC 12 reports false overlaps in std::string concatenation (GCC bug 105329).
target_compile_options(noisevo_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
                                                  $<$<BOOL:${NOISEVO_WERROR}>:-Werror>)
if(NOISEVO_SANITIZE)
  # float-cast-overflow is not part of GCC's "undefined": a double outside an int's range cast to int is UB.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

if(NOISEVO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "NOISEVO_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  # Every source gets libFuzzer's coverage and the sanitizers; a sanitizer report aborts (a crash to libFuzzer).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# Where the shared reference data lives (beside the project); tests skip when it is absent.
set(NOISEVO_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Reference data folder")

add_subdirectory(estimators)
add_subdirectory(sim)
add_subdirectory(tools)

if(NOISEVO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOISEVO_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()
if(NOISEVO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Install and export the libraries so another project can find_package(noisevo).
include(CMakePackageConfigHelpers)
set(NOISEVO_EXPORTED noisevo_geometry noisevo_estimators noisevo_sim noisevo_eval)
set(NOISEVO_HAVE_TESTING OFF)
if(TARGET noisevo_testing)
  list(APPEND NOISEVO_EXPORTED noisevo_testing)
  set(NOISEVO_HAVE_TESTING ON)
endif()
install(TARGETS ${NOISEVO_EXPORTED}
        EXPORT noisevoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY estimators sim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/noisevo
        FILES_MATCHING PATTERN "*.h" PATTERN "*_test.cc" EXCLUDE)
install(EXPORT noisevoTargets NAMESPACE noisevo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/noisevo)
configure_package_config_file(cmake/noisevoConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/noisevoConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/noisevo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/noisevoConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/noisevoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/noisevoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/noisevo)
