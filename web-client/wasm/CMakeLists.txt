# spherelet::client: the web client's synthesis core (client_core.h) and its C functions
# (client_api.h), native; build-wasm.sh compiles the same sources with em++ for the browser.
find_package(Protobuf 3.21 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(spherelet_client STATIC client_core.cpp client_api.cpp)
add_library(spherelet::client ALIAS spherelet_client)
target_include_directories(spherelet_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spherelet_client PUBLIC spherelet::core PRIVATE spherelet_warnings)

# The native tool tests compare with the WebAssembly module (and the benchmark runs beside it).
add_executable(spherelet-client client_tool.cpp)
target_link_libraries(spherelet-client PRIVATE spherelet::client spherelet::proto CLI11::CLI11
                                               nlohmann_json::nlohmann_json spherelet_warnings)

# The .wasm, when em++ is installed (scripts/setup.sh installs it): rebuilt when a source changes.
# The sanitizer presets turn it off: em++ output is not sanitized, and the ci build makes the same.
option(SPHERELET_WASM "Build the WebAssembly client core (and its Node test) when em++ is found" ON)
if(SPHERELET_WASM)
  find_program(SPHERELET_EMXX em++)
endif()
if(SPHERELET_WASM AND SPHERELET_EMXX)
  set(SPHERELET_CLIENT_WASM ${CMAKE_CURRENT_BINARY_DIR}/spherelet_client.wasm
      CACHE INTERNAL "the web client's WebAssembly core")
  # The codec target's own sources (build-wasm.sh compiles the same core/src/*.cpp) and headers.
  get_target_property(SPHERELET_CORE_SOURCES_FOR_WASM spherelet_core SOURCES)
  file(GLOB SPHERELET_CORE_HEADERS_FOR_WASM CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/core/include/spherelet/core/*.h)
  add_custom_command(
    OUTPUT ${SPHERELET_CLIENT_WASM}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build-wasm.sh ${SPHERELET_CLIENT_WASM}
    DEPENDS build-wasm.sh client_api.cpp client_api.h client_core.cpp client_core.h
            bit_cast_compat.h ${SPHERELET_CORE_SOURCES_FOR_WASM}
            ${SPHERELET_CORE_HEADERS_FOR_WASM}
    COMMENT "em++: the web client's core as WebAssembly"
    VERBATIM)
  add_custom_target(spherelet_client_wasm ALL DEPENDS ${SPHERELET_CLIENT_WASM})
else()
  unset(SPHERELET_CLIENT_WASM CACHE)
  message(STATUS "no em++ (or SPHERELET_WASM=OFF): no WebAssembly client core; the Node test "
                 "web_client.synthesis is reported as skipped (tests/CMakeLists.txt)")
endif()
