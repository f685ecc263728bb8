# spherelet::core: the codec (docs/design.md, "Layers"). C++20 and Eigen only: no file, socket,
# format or networking, and every source also compiles to WebAssembly (web-client/wasm/ takes its
# list from this target's SOURCES).
file(GLOB SPHERELET_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(spherelet_core ${SPHERELET_CORE_SOURCES})
add_library(spherelet::core ALIAS spherelet_core)
target_include_directories(spherelet_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(spherelet_core PUBLIC Eigen3::Eigen PRIVATE Threads::Threads spherelet_warnings)
target_compile_features(spherelet_core PUBLIC cxx_std_20)
