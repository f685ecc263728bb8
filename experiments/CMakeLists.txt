# spherelet::experiments: the paper's experiments (section 5) as library code, so that the CLI
# runs them and the tests check their findings.
add_library(spherelet_experiments src/brdf.cpp src/compression_curve.cpp src/earth.cpp
                                  src/plot.cpp src/sqrt_abs.cpp)
add_library(spherelet::experiments ALIAS spherelet_experiments)
target_include_directories(spherelet_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(spherelet_experiments PUBLIC spherelet::core PRIVATE spherelet::ingest
                                                                   spherelet_warnings)
