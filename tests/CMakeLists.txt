include(GoogleTest)

# One test file per header: tests/core/foo_test.cpp tests core/include/spherelet/core/foo.h.
file(GLOB SPHERELET_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp)
add_executable(spherelet_core_tests ${SPHERELET_CORE_TESTS})
target_link_libraries(spherelet_core_tests PRIVATE spherelet::core GTest::gtest GTest::gtest_main
                                                   GTest::gmock spherelet_warnings)
gtest_discover_tests(spherelet_core_tests DISCOVERY_TIMEOUT 60)
