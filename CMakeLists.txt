cmake_minimum_required(VERSION 3.24)
project(facetrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FACETRACK_BUILD_TESTS "Build the tests" ON)
option(FACETRACK_BUILD_BENCH "Build the benchmarks" ON)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(Threads REQUIRED)

# Warnings apply to our own code only (every target links facetrack_warnings); generated IDL code
# is compiled without them. CI builds with FACETRACK_WERROR=ON: a warning fails the build.
option(FACETRACK_WERROR "Treat warnings as errors" OFF)
add_library(facetrack_warnings INTERFACE)
target_compile_options(facetrack_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${FACETRACK_WERROR}>:-Werror>)

# Sanitizers (scripts/test --sanitizers): every target, ours and the generated IDL code, built with
# FACETRACK_SANITIZE (address,undefined or thread; clang), and any report is fatal. FACETRACK_FUZZ
# (clang) adds libFuzzer's coverage to everything and builds tests/fuzz as libFuzzer binaries.
set(FACETRACK_SANITIZE "" CACHE STRING "sanitizers to build with: address,undefined | thread | empty")
option(FACETRACK_FUZZ "Build the fuzzers with libFuzzer (clang)" OFF)
if(FACETRACK_SANITIZE)
  add_compile_options(-fsanitize=${FACETRACK_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=${FACETRACK_SANITIZE})
endif()
if(FACETRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FACETRACK_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(cmake/FacetrackIdl.cmake)

add_subdirectory(idl)
add_subdirectory(components)
add_subdirectory(apps)

if(FACETRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FACETRACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
