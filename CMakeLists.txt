cmake_minimum_required(VERSION 3.25)
project(spherelet VERSION 0.1.0 LANGUAGES CXX)

# One library target per folder (../shared/DESIGN.md, "Layers"); arrows between them are the only
# allowed includes: cli -> core, bench -> core, tests -> everything.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPHERELET_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(SPHERELET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPHERELET_CLANG_TIDY "Run clang-tidy while compiling" OFF)
option(SPHERELET_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPHERELET_BUILD_BENCH "Build the Google Benchmark targets" ON)

add_library(spherelet_warnings INTERFACE)
target_compile_options(spherelet_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                   -Wconversion -Wno-sign-conversion)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports a false -Wrestrict inside libstdc++'s string concatenation (GCC bug 105329).
  target_compile_options(spherelet_warnings INTERFACE -Wno-restrict)
endif()
if(SPHERELET_WERROR)
  target_compile_options(spherelet_warnings INTERFACE -Werror)
endif()
if(SPHERELET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SPHERELET_CLANG_TIDY)
  find_program(CLANG_TIDY_EXE NAMES clang-tidy REQUIRED)
  set(CMAKE_CXX_CLANG_TIDY ${CLANG_TIDY_EXE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)

add_subdirectory(core)
add_subdirectory(ingest)
add_subdirectory(experiments)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(cli)
add_subdirectory(web-client/wasm)

if(SPHERELET_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SPHERELET_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
