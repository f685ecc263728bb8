# spherelet::server: the Boost.Beast HTTP server (docs/design.md, "HTTP API"; docs/http.md);
# depends on spherelet::service, spherelet::proto and nlohmann/json, with zlib for gzip, libpng for
# map tiles, libtiff and libgeotiff for GeoTIFF grids and spdlog for the request log.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
# libgeotiff ships no CMake package on Debian 12: its header folder and library by name.
find_path(GEOTIFF_INCLUDE_DIR geotiff/geotiff.h REQUIRED)
find_library(GEOTIFF_LIBRARY geotiff REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# The OpenAPI description (openapi/openapi.json) compiled in as a string; editing it reconfigures.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/openapi/openapi.json SPHERELET_OPENAPI_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS openapi/openapi.json)
configure_file(openapi/openapi_document.h.in generated/openapi_document.h @ONLY)

file(GLOB SPHERELET_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(spherelet_server STATIC ${SPHERELET_SERVER_SOURCES})
add_library(spherelet::server ALIAS spherelet_server)
target_include_directories(spherelet_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated
                                   ${GEOTIFF_INCLUDE_DIR})
target_link_libraries(spherelet_server
                      PUBLIC spherelet::service spherelet::proto
                      PRIVATE Boost::headers nlohmann_json::nlohmann_json ZLIB::ZLIB PNG::PNG TIFF::TIFF ${GEOTIFF_LIBRARY}
                              spdlog::spdlog Threads::Threads spherelet_warnings)
# Asio without its deprecated interfaces. (No BOOST_BEAST_USE_STD_STRING_VIEW: Beast tests only
# whether it is defined, and every translation unit that includes Beast must agree on it.)
target_compile_definitions(spherelet_server PRIVATE BOOST_ASIO_NO_DEPRECATED)
target_compile_features(spherelet_server PUBLIC cxx_std_20)
