cmake_minimum_required(VERSION 3.25)
# A build directory configured before the Python module existed (its cache has project()'s
# nadir_BINARY_DIR, looked at before project() sets it, but no NADIR_PYTHON) keeps building
# without it (cmake/python.cmake): the module makes every object position-independent, i.e. a
# full rebuild, which an existing build should not get unasked. A new build directory builds the
# module whenever its dependencies are found.
if(DEFINED CACHE{nadir_BINARY_DIR} AND NOT DEFINED CACHE{NADIR_PYTHON})
  set(NADIR_PYTHON_EXISTING_BUILD ON)
endif()
project(nadir VERSION 0.1.0 LANGUAGES CXX)

# nadir: largest disturbance a power system takes while its frequency meets the grid code.
# One library per folder, dependencies one way: stl (no numerical library) <- engine -> sim; plot
# beside engine; report (text, JSON, figures of every result) on engine and plot; core (errors,
# formatting, fits) under all of them; apps and the Python module (python/) on top.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(NADIR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NADIR_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Unity build: each target compiled as a few translation units of up to 8 source files (CMake's
# UNITY_BUILD), so the headers every file includes (Eigen, nlohmann-json, gtest, pybind11) are
# parsed, and their inline templates compiled, once per batch instead of once per file. For
# builds from scratch (scripts/test.sh and scripts/sanitize.sh turn it on: CI builds everything
# once); OFF by default, since a developer's incremental build then recompiles a whole batch for
# one edited file. The code is the same either way (file-local names are distinct across each
# target's files, which unity builds require).
option(NADIR_UNITY_BUILD "Compile each target in unity batches (builds from scratch, CI)" OFF)
if(NADIR_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
set(NADIR_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address,undefined' or 'thread'")

if(NADIR_SANITIZE)
  # -g1: function names and line tables for the reports, without full debug info (which would
  # make the sanitizer builds of CI markedly slower to compile).
  add_compile_options(-fsanitize=${NADIR_SANITIZE} -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${NADIR_SANITIZE})
  # With the sanitizers GCC 12 also warns "'__Y' is used uninitialized" inside its own
  # avx512fintrin.h (the _mm512_undefined idiom, reached through Eigen): ~170 lines of noise per
  # CI run. The Release build keeps the warning, so real ones still show there.
  add_compile_options(-Wno-uninitialized)
endif()
add_compile_options(-Wall -Wextra)
# GCC 12 reports spurious "may be used uninitialized" inside Eigen's AVX-512 packet code
# (avx512fintrin.h) once -march=native enables it; the warning is off so real ones stay visible.
add_compile_options(-Wno-maybe-uninitialized)
# GCC 12 also reports a spurious -Wrestrict "accessing 9223372036854775810 or more bytes" in
# libstdc++'s char_traits when a short string literal is prepended to a std::string at -O2 (a
# known false positive of GCC 12, e.g. google/benchmark#1398); it fired in plot/ and hid nothing.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
# No fused multiply-add contraction: the simulator's vector loops and their scalar epilogues must
# give the same bits for a scenario whichever lane it lands in (results independent of batch size).
add_compile_options(-ffp-contract=off)
option(NADIR_NATIVE "Optimise for this machine's CPU (-march=native): wider vectors in the step loop" ON)
# Also in the sanitizer builds, so that they check the AVX-512/AVX2 paths that really run (the
# Philox lanes, the sine, the register tiles), not only the scalar fallbacks.
if(NADIR_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# SHA-256 of the input files in the HTML report's "reproduce" block (libssl-dev).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# The Python module (python/, docs/python.md): NADIR_PYTHON is ON by default when Debian's Python
# development files, pybind11 and numpy are found (cmake/python.cmake; ON makes them required).
# A Python extension is a shared object, so every library is then compiled as position-independent
# code; -fno-semantic-interposition keeps GCC's inlining and direct calls within each library as
# in the non-PIC build (no symbol of ours is meant to be interposed).
include(cmake/python.cmake)
if(NADIR_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()

# Version string with the git commit; re-configured when HEAD moves so it never goes stale.
find_package(Git QUIET)
set(NADIR_GIT_COMMIT "unknown")
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE NADIR_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE _git_rc)
  if(NOT _git_rc EQUAL 0)
    set(NADIR_GIT_COMMIT "unknown")
  endif()
  execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE _git_dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_git_dirty)
    string(APPEND NADIR_GIT_COMMIT "-dirty")
  endif()
  foreach(_f HEAD index)
    if(EXISTS ${CMAKE_SOURCE_DIR}/.git/${_f})
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/.git/${_f})
    endif()
  endforeach()
endif()
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/nadir/version.hpp @ONLY)

add_subdirectory(core)
add_subdirectory(stl)
add_subdirectory(plot)
add_subdirectory(sim)
add_subdirectory(engine)
add_subdirectory(report)
add_subdirectory(apps)

if(NADIR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# After enable_testing(): python/ registers its pytest files as CTest tests.
if(NADIR_PYTHON)
  add_subdirectory(python)
endif()
if(NADIR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
