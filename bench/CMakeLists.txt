# Google Benchmark targets (run with --benchmark_format=json for machine-readable output).
add_executable(spherelet_transform_bench transform_bench.cpp)
target_link_libraries(spherelet_transform_bench PRIVATE spherelet::core benchmark::benchmark
                                                        spherelet_warnings)

add_executable(spherelet_point_synthesis_bench point_synthesis_bench.cpp)
target_link_libraries(spherelet_point_synthesis_bench PRIVATE spherelet::core benchmark::benchmark
                                                              spherelet_warnings)
