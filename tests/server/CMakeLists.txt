# tests/server/foo_test.cpp tests server/include/spherelet/server/foo.h; server_test.cpp and
# server_region_test.cpp start the real server (server.h) on an ephemeral loopback port, on a
# forest built in the set-up from Debian's etopo60, and talk to it with Beast's client.
include(GoogleTest)
find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(GDAL 3 REQUIRED)
find_package(PNG REQUIRED)
file(GLOB SPHERELET_SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(spherelet_server_tests ${SPHERELET_SERVER_TESTS})
target_link_libraries(spherelet_server_tests PRIVATE spherelet::server spherelet::ingest
                                                     Boost::headers nlohmann_json::nlohmann_json PNG::PNG GDAL::GDAL
                                                     GTest::gtest GTest::gtest_main
                                                     spherelet_warnings)
# server_openapi_test.cpp compares /v1/openapi.json with the file in the source tree.
target_compile_definitions(spherelet_server_tests PRIVATE SPHERELET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(spherelet_server_tests DISCOVERY_TIMEOUT 60)
