# spherelet::service: the engine facade the server calls (docs/design.md, "Layers"): regions at an
# error bound, patches, elevations. Core + store; no networking.
file(GLOB SPHERELET_SERVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(spherelet_service ${SPHERELET_SERVICE_SOURCES})
add_library(spherelet::service ALIAS spherelet_service)
target_include_directories(spherelet_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(spherelet_service PUBLIC spherelet::store PRIVATE spherelet_warnings)
target_compile_features(spherelet_service PUBLIC cxx_std_20)
