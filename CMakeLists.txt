cmake_minimum_required(VERSION 3.20)
project(saltation VERSION 0.1.0 LANGUAGES CXX)

# Simulation of wind-blown sand after Carneiro, Paehtz & Herrmann (PRL 2011).
# Targets: saltation_core (no GL), saltation_render (OSMesa), the saltation app,
# the tests and the benchmarks.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SALTATION_RENDER "Build the OSMesa renderer" ON)
option(SALTATION_TESTS "Build the tests" ON)
option(SALTATION_BENCH "Build the benchmarks" ON)
option(SALTATION_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(SALTATION_WERROR "Treat warnings as errors (CI builds with it)" OFF)

# Instruction set: x86-64-v3 (AVX2) when this machine runs it, so the drag pass vectorizes. The
# results do not depend on it: no FMA contraction, and vector add/mul/div/sqrt round as scalar ones.
include(CheckCXXSourceRuns)
if(NOT DEFINED SALTATION_ARCH)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx2\") ? 0 : 1; }"
                        SALTATION_HOST_HAS_V3)
  unset(CMAKE_REQUIRED_FLAGS)
  if(SALTATION_HOST_HAS_V3)
    set(SALTATION_ARCH "x86-64-v3" CACHE STRING "Value for -march (empty: compiler default)")
  else()
    set(SALTATION_ARCH "" CACHE STRING "Value for -march (empty: compiler default)")
  endif()
endif()
if(SALTATION_ARCH)
  add_compile_options(-march=${SALTATION_ARCH})
endif()

# Reproducible floating point: no fused multiply-add contraction, no fast-math.
# -fno-math-errno and -fno-trapping-math let loops with sqrt and selects vectorize; neither
# changes a computed value.
add_compile_options(-ffp-contract=off -fno-math-errno -fno-trapping-math -fopenmp-simd)
# scripts/sanitize.sh (CI) builds the core and its tests with AddressSanitizer (LeakSanitizer with
# it) and UBSan, plus float-to-integer conversions out of range; any finding ends the program.
# float-divide-by-zero is not among them: IEEE division by zero is defined, and the branch-free
# cube root of the drag pass (core/drag.h) divides 0 by 0 at x = 0 in every lane and then selects
# 0, which keeps the pass vectorized (27 of the core tests stop there with it: README, "Tests and
# CI").
if(SALTATION_SANITIZE)
  set(SALTATION_SANITIZERS "address,undefined,float-cast-overflow"
      CACHE STRING "The -fsanitize= list of SALTATION_SANITIZE")
  add_compile_options(-fsanitize=${SALTATION_SANITIZERS} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${SALTATION_SANITIZERS})
endif()

function(saltation_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(SALTATION_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast, for `saltation serve` (header-only)

add_subdirectory(src)

if(SALTATION_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SALTATION_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
