cmake_minimum_required(VERSION 3.22)
project(stabnet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Release at -O2 (as Debian builds its packages), not CMake's default -O3:
# measured side by side twice on 2 cores, the program's clean build took
# 136 s at -O2 against 169 s at -O3 (257 against 320 s of compiler CPU), and
# neither `stabnet run` (44.8 against 46.3 s) nor `stabnet bench cosim` was
# faster at -O3 (docs/PERFORMANCE.md, 2026-12-18). Results are reproducible
# within a build, not across optimisation levels: GCC forms fused
# multiply-adds differently, so the last bits differ. A level given on the
# command line (-DCMAKE_CXX_FLAGS_RELEASE=...) is kept.
if(CMAKE_CXX_FLAGS_RELEASE STREQUAL "-O3 -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
endif()

option(STABNET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STABNET_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Unity build: each library compiles as a few large translation units instead
# of one per file. On 2 cores it cuts the build's CPU time by about a quarter
# (the same Eigen, Fast DDS, JSON and YAML templates are no longer
# instantiated and optimised once per file; docs/PERFORMANCE.md). The
# sanitizer build turns it off, so every file is also compiled on its own and
# must stand alone (its own includes, no reliance on a neighbour's helpers).
option(STABNET_UNITY "Unity build (batches of 8 files per translation unit)" ON)
if(STABNET_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
# No precompiled header: one shared PCH (Eigen/Dense, nlohmann JSON,
# yaml-cpp, the C++ library) saved 1.5-4.5 s per unity batch, but a batch's
# time is mostly template instantiation and optimisation, and the 180 MB
# PCH's own build and loading ate the rest: whole builds 377/361 s and
# 332/376 s of CPU without/with it (docs/PERFORMANCE.md, 2026-12-16).
# Eigen's kernels (network training) run about 2.3x faster with this CPU's
# vector units (AVX2/FMA) than with the x86-64 baseline (SSE2). Turn off for
# a binary that must run on other machines.
option(STABNET_NATIVE "Compile for this machine's CPU (-march=native)" ON)
# libFuzzer targets for the loaders (fuzz/): clang only, a build folder of
# their own (`make fuzz`); everything compiled with coverage and ASan/UBSan.
option(STABNET_FUZZ "Build the libFuzzer targets (clang)" OFF)

find_package(SUNDIALS 6.4 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)

# Warnings are errors in our own code.
add_library(stabnet_warnings INTERFACE)
target_compile_options(stabnet_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)
if(STABNET_NATIVE)
  # Without AVX-512: GCC 12's AVX-512 intrinsic headers raise false
  # -W(maybe-)uninitialized warnings inside Eigen, which break -Werror, and
  # measured no faster for our matrix sizes.
  add_compile_options(-march=native -mno-avx512f)
endif()
if(STABNET_SANITIZE)
  # GCC 12 with the sanitizers at -O2 reports -Wmaybe-uninitialized inside
  # yaml-cpp's headers (node/impl.h) that the normal build does not: keep it
  # a warning there, an error nowhere else.
  target_compile_options(stabnet_warnings INTERFACE -Wno-error=maybe-uninitialized)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(STABNET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "STABNET_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # clang warns where GCC does not: warnings stay warnings in this build.
  target_compile_options(stabnet_warnings INTERFACE -Wno-error)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The order of the directories is the order in which Ninja (1.11, Debian 12)
# starts the compilations that are ready: it takes the first one in
# build.ninja, not the longest. The generated IDL code first (fastddsgen, a
# Java start, and the DDS code wait for it), then the longest unity batches
# (the program's, the plant's, the analysis's, the phases'), the short ones
# last: otherwise the program's batch, the longest, started last and ran
# alone on one core at the end (docs/PERFORMANCE.md). Nothing else depends on
# this order (targets are linked by name).
add_subdirectory(common)
add_subdirectory(control)
add_subdirectory(idl)
add_subdirectory(app)
add_subdirectory(plant)
add_subdirectory(analysis)
add_subdirectory(orchestrator)
add_subdirectory(stabilizers)
add_subdirectory(services)
add_subdirectory(config)
add_subdirectory(formats)
# Not in the program: the C API library and its Octave interface.
add_subdirectory(capi)
add_subdirectory(octave)  # optional: needs mkoctfile

if(STABNET_FUZZ)
  add_subdirectory(fuzz)
endif()

enable_testing()
add_subdirectory(tests)
if(STABNET_BUILD_BENCH AND NOT STABNET_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
