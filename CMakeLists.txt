cmake_minimum_required(VERSION 3.25)
project(spherelet VERSION 0.1.0 LANGUAGES CXX)

# One library target per folder (docs/design.md, "Layers"); the includes follow the arrows
# server -> service -> store -> core, web-client/wasm -> core, ingest -> core
# (scripts/check-layers.py, run by ctest); the tools (cli, tests, bench, fuzz) may include any
# layer.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPHERELET_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(SPHERELET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPHERELET_TSAN "Build with ThreadSanitizer (the tsan preset: the server tests)" OFF)
option(SPHERELET_FUZZ "Build the libFuzzer targets of fuzz/ (clang only; see docs/reliability.md)" OFF)
option(SPHERELET_CLANG_TIDY "Run clang-tidy while compiling" OFF)
option(SPHERELET_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPHERELET_BUILD_BENCH "Build the Google Benchmark targets" ON)
# The WebAssembly client core (web-client/wasm/) needs em++; without it the Node test that checks
# the WASM build against the native one (web_client.synthesis) cannot run. Locally it is then
# registered as a skipped placeholder; CI (the ci preset) turns this on, so that a machine without
# em++ fails at configure time instead of passing without the test.
option(SPHERELET_REQUIRE_WASM
       "Fail to configure unless the WebAssembly client core is built (em++ found, SPHERELET_WASM on)"
       OFF)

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
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SPHERELET_TSAN)
  if(SPHERELET_SANITIZE)
    message(FATAL_ERROR "SPHERELET_TSAN and SPHERELET_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(SPHERELET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPHERELET_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage feedback for everything the fuzz targets link; only they link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SPHERELET_CLANG_TIDY)
  find_program(CLANG_TIDY_EXE NAMES clang-tidy REQUIRED)
  set(CMAKE_CXX_CLANG_TIDY ${CLANG_TIDY_EXE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)

add_subdirectory(core)
add_subdirectory(store)
add_subdirectory(service)
add_subdirectory(ingest)
add_subdirectory(experiments)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(cli)
add_subdirectory(tools)
add_subdirectory(web-client/wasm)
if(SPHERELET_REQUIRE_WASM AND NOT SPHERELET_CLIENT_WASM)
  if(NOT SPHERELET_WASM)
    set(SPHERELET_WASM_WHY "SPHERELET_WASM is OFF")
    set(SPHERELET_WASM_FIX "Configure with -DSPHERELET_WASM=ON")
  else()
    set(SPHERELET_WASM_WHY "em++ was not found")
    set(SPHERELET_WASM_FIX "Install it (apt-get install emscripten; scripts/setup.sh does)")
  endif()
  message(FATAL_ERROR
          "SPHERELET_REQUIRE_WASM is ON (the ci preset sets it) but the WebAssembly client core "
          "cannot be built: ${SPHERELET_WASM_WHY}, so the test web_client.synthesis (the WASM "
          "synthesis against the native one) could not run. ${SPHERELET_WASM_FIX}, or configure "
          "with -DSPHERELET_REQUIRE_WASM=OFF to build without it (the test is then reported as "
          "skipped).")
endif()

if(SPHERELET_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SPHERELET_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
if(SPHERELET_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
