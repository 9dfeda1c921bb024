cmake_minimum_required(VERSION 3.25)
project(col VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ccache (Debian's) when present: deploy/test.sh sets CCACHE_BASEDIR to the checkout, so a
# fresh clone (CI's) reuses the objects of an earlier build on this machine.
find_program(COL_CCACHE ccache)
if(COL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${COL_CCACHE})
endif()

option(COL_WERROR "Treat warnings in col's own code as errors" ON)
option(COL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(COL_BUILD_TESTS "Build tests and benchmarks" ON)
# The Python package (python/, docs/python.md). Not under the sanitizers or the
# clang presets: an extension loaded into an unsanitized interpreter needs
# LD_PRELOAD of libasan, and the tsa/fuzz presets build libraries only.
option(COL_BUILD_PYTHON "Build the col Python module (pybind11)" ON)
# clang only: checks the COL_GUARDED_BY / COL_REQUIRES annotations (idl/base/thread_annotations.h)
# and fails the build on a violation, even with COL_WERROR off (deploy/tsa-check.sh).
option(COL_THREAD_SAFETY_ANALYSIS "Build col's own code with clang -Wthread-safety -Werror=thread-safety" OFF)
# clang only: every library built with libFuzzer's coverage instrumentation, ASan and UBSan, and
# the fuzz targets of tests/fuzz (preset `fuzz`, ctest -L fuzz; docs/fuzzing.md).
option(COL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, ASan + UBSan)" OFF)
if(COL_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "COL_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14)")
endif()
if(COL_THREAD_SAFETY_ANALYSIS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "COL_THREAD_SAFETY_ANALYSIS needs clang (CMAKE_CXX_COMPILER=clang++-14)")
endif()

if(COL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(COL_FUZZ)
  # fuzzer-no-link: coverage feedback from every library; only the targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies: Debian 12 packages only (see deploy/install-deps.sh).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Protobuf REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(box2d REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
# Pictures and the pilot's window (envsim/render, actors/pilot): Cairo, giflib, SDL2.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)
find_package(GIF REQUIRED)
find_package(SDL2 REQUIRED)

# col_warnings(target): the warning set for col's own code (not generated code).
function(col_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  if(COL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(COL_THREAD_SAFETY_ANALYSIS)
    target_compile_options(${target} PRIVATE -Wthread-safety -Werror=thread-safety)
  endif()
endfunction()

# Every executable lands in build/<preset>/bin, so col-launch finds its siblings.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Linked into every executable that deletes DDS readers, so ASan builds skip one
# known false report inside libfastrtps (see the file).
set(COL_ASAN_OPTIONS_SRC ${CMAKE_SOURCE_DIR}/idl/dds/asan_options.cc)

# Every include is rooted at the repository: #include "replay/selectors/interface.h".
include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(idl)
add_subdirectory(envsim)
add_subdirectory(replay)
add_subdirectory(learner)
add_subdirectory(actors)
add_subdirectory(deploy/train)
add_subdirectory(deploy/launch)
add_subdirectory(deploy/env)
if(COL_BUILD_PYTHON AND NOT COL_SANITIZE AND NOT COL_FUZZ AND NOT COL_THREAD_SAFETY_ANALYSIS)
  add_subdirectory(python)
  set(COL_HAVE_PYTHON ON)
endif()

if(COL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()

if(COL_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
