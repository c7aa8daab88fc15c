# aprsph: compressible SPH with two-way adaptive particle refinement, and its verification harness.
cmake_minimum_required(VERSION 3.25)
project(aprsph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(APRSPH_BUILD_TESTS "Build the GoogleTest suites and register ctest tests" ON)
option(APRSPH_NATIVE "Optimise for the build machine (-march=native)" OFF)
option(APRSPH_FUZZ "Build the libFuzzer targets (clang; see ci/fuzz)" OFF)
# The decomposition over MPI processes (solver/mpi, header-only) and its agreement tests. The
# library and the aprsph command do not link MPI either way; AUTO builds the tests when MPI is found.
set(APRSPH_MPI AUTO CACHE STRING "MPI agreement tests: ON, OFF or AUTO (when an MPI library is found)")

# Debian's system interpreter carries python3-numpy/h5py/matplotlib/pytest; another python3 may
# come first on PATH (pyenv), so the interpreter is pinned here and passed to every script.
set(APRSPH_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with numpy, h5py, matplotlib, pytest")

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
set(APRSPH_WITH_MPI OFF)
if(APRSPH_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(APRSPH_WITH_MPI ON)
elseif(APRSPH_MPI STREQUAL "AUTO")
  find_package(MPI QUIET COMPONENTS CXX)
  set(APRSPH_WITH_MPI ${MPI_CXX_FOUND})
endif()
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

# Warnings and optimisation flags as an INTERFACE target that every layer links.
# -fno-trapping-math: nothing here reads floating-point exception flags, and with it GCC turns the
# pair loops' conditions into selects and vectorises them (forces.hpp, density.hpp); the values
# are the same (no reassociation: the sums keep their order and their bits).
add_library(aprsph_options INTERFACE)
target_compile_options(aprsph_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter
  $<$<CONFIG:Release>:-O3 -fno-math-errno -fno-trapping-math>
  $<$<CONFIG:RelWithDebInfo>:-O2 -fno-math-errno -fno-trapping-math>)
if(APRSPH_NATIVE)
  target_compile_options(aprsph_options INTERFACE -march=native)
endif()

if(APRSPH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  include(${PROJECT_SOURCE_DIR}/cmake/AprsphTesting.cmake)
endif()

# Layers, in dependency order: reference (plain values) and solver (the library) know nothing of
# each other; verification uses both; problems plug into verification.
add_subdirectory(reference)
add_subdirectory(solver)
add_subdirectory(verification)
add_subdirectory(bench)
add_subdirectory(fuzz)

# cmake --install: the CLI, the libraries and their headers, and a package config so that another
# project can find_package(aprsph) and link aprsph::solver; CPack builds a .deb of the same tree.
include(cmake/AprsphInstall.cmake)
