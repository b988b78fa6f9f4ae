cmake_minimum_required(VERSION 3.25)
project(glean VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(GLEAN_NATIVE "Tune the numeric code for this machine's CPU (-march=native)" ON)
# The instruction set of that tuning. Shipped models are trained with one pinned set
# (x86-64-v3, the "pinned" preset) so that any x86-64-v3 machine reproduces them bit for bit.
set(GLEAN_MARCH "native" CACHE STRING "-march of the numeric code when GLEAN_NATIVE is on")
option(GLEAN_BUILD_TESTS "Build the tests" ON)
option(GLEAN_BUILD_BENCHMARKS "Build glean-bench" ON)
option(GLEAN_TEST_PCH "Compile the headers the tests share once (tests/testing/precompiled_headers.h)"
       ON)
option(GLEAN_BUILD_SIM "Build the arm simulator glean-sim" ON)
# A target's sources compiled in batches of 8 (CMake's unity build): each batch parses the gRPC,
# protobuf and Eigen headers once instead of once a file, which cuts a fresh build's CPU time
# several times over (docs/reliability.md). The bits are the same either way: no file-local name
# is defined twice in a target, and no multiply-add is fused, so inlining across a batch rounds
# as before (scripts/compare_builds.sh). OFF rebuilds an edited file alone. The kernels and the
# generated protobuf code always compile alone.
option(GLEAN_UNITY_BUILD "Compile each target's sources in batches (CMake unity build)" ON)
set(CMAKE_UNITY_BUILD ${GLEAN_UNITY_BUILD})
option(GLEAN_FUZZ "Link the fuzz targets with libFuzzer (clang; fuzz/README.md)" OFF)
set(GLEAN_SANITIZE "" CACHE STRING
    "Sanitizers for every target, as -fsanitize takes them: address,undefined or thread")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GleanTargets)
include(GleanRevision)

find_package(Threads REQUIRED)
find_package(absl REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(gRPC REQUIRED)
find_package(prometheus-cpp REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(CLI11 REQUIRED)

if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # GCC in ISO mode fuses no multiply-adds; clang would within an expression. The same rounding
  # keeps results bit-identical across the two compilers.
  add_compile_options(-ffp-contract=off)
endif()
if(GLEAN_SANITIZE)
  # Every target, ours and the tests', so that a report points into our code; UB stops the run.
  add_compile_options(-fsanitize=${GLEAN_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${GLEAN_SANITIZE})
endif()
if(GLEAN_FUZZ)
  # Coverage for libFuzzer in every library a fuzz target reaches; only the targets link it.
  add_compile_options(-fsanitize=fuzzer-no-link
                      -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/coverage_ignorelist.txt)
endif()

# Warnings as errors on our own targets only (docs/architecture.md sec. 5.9).
add_library(glean_warnings INTERFACE)
target_compile_options(glean_warnings INTERFACE -Wall -Wextra -Werror -Wno-unused-parameter)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # The ABSL_GUARDED_BY / ABSL_EXCLUSIVE_LOCKS_REQUIRED annotations, checked: the sanitizer builds
  # (clang) of the test command fail on a member touched without its mutex.
  target_compile_options(glean_warnings INTERFACE -Wthread-safety)
endif()
if(GLEAN_NATIVE)
  add_library(glean_native INTERFACE)
  # GCC 12 reports false (maybe-)uninitialized warnings inside its own AVX-512 intrinsics
  # headers when Eigen inlines them (GCC bug 105593).
  target_compile_options(glean_native INTERFACE -march=${GLEAN_MARCH})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(glean_native INTERFACE -Wno-uninitialized -Wno-maybe-uninitialized)
  endif()
else()
  add_library(glean_native INTERFACE)
endif()
add_library(glean::warnings ALIAS glean_warnings)
add_library(glean::native ALIAS glean_native)

if(GLEAN_BUILD_TESTS OR GLEAN_FUZZ)
  enable_testing()
endif()
if(GLEAN_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# The test helpers (tests/testing/), which the tests and the benches' daemon runs share; first,
# since every test reuses the precompiled headers defined there.
add_subdirectory(tests/testing)
add_subdirectory(base)
add_subdirectory(flags)
add_subdirectory(proto)
add_subdirectory(models)
add_subdirectory(train)
add_subdirectory(rpc)
add_subdirectory(client)
# sim/ always: the arm frame (glean::sim_arm_frame) is a data convention the experiments use;
# the simulator itself is built only with GLEAN_BUILD_SIM.
add_subdirectory(sim)
add_subdirectory(experiments)
add_subdirectory(sweep)
add_subdirectory(cli)
add_subdirectory(server)
add_subdirectory(fuzz)
if(GLEAN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(GLEAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
