# Google Benchmark targets (run with --benchmark_format=json for machine-readable output).
add_executable(spherelet_transform_bench transform_bench.cpp)
target_link_libraries(spherelet_transform_bench PRIVATE spherelet::core benchmark::benchmark
                                                        spherelet_warnings)
# The bandwidth reference is a loop of a few instructions: where the linker happens to put it, it
# either fits one 64-byte line or straddles two and runs at half the speed (0.09 against 0.17 ms at
# tetrahedron level 9 on this machine, from the same source). Aligned, it is the same in every build.
target_compile_options(spherelet_transform_bench PRIVATE
                       $<$<CXX_COMPILER_ID:GNU,Clang>:-falign-loops=64>)

add_executable(spherelet_point_synthesis_bench point_synthesis_bench.cpp)
target_link_libraries(spherelet_point_synthesis_bench PRIVATE spherelet::core benchmark::benchmark
                                                              spherelet_warnings)

# The serving engine on a forest file: region selection, elevation from the store against dense.
add_executable(spherelet_serve_engine_bench serve_engine_bench.cpp)
target_link_libraries(spherelet_serve_engine_bench PRIVATE spherelet::service benchmark::benchmark
                                                           spherelet_warnings)

# Issue 8's fidelity against the raster at its own samples, per basis and threshold (bench/run-all).
add_executable(spherelet_fidelity_bench fidelity.cpp)
target_link_libraries(spherelet_fidelity_bench PRIVATE spherelet::core spherelet::ingest
                                                       spherelet_warnings)

# Where the region rule's bytes go: stop bounds against actual errors, closure rings (issues 4, 8).
add_executable(spherelet_region_excess region_excess.cpp)
target_link_libraries(spherelet_region_excess PRIVATE spherelet::service spherelet_warnings)

# Probes of kernel layouts for issue 2 (docs/benchmarks.md, "Kernel layout"): the structured
# per-root grid against the table kernels, and layouts of the lifting's scatter.
foreach(probe structured_probe update_probe)
  add_executable(spherelet_${probe} ${probe}.cpp)
  target_link_libraries(spherelet_${probe} PRIVATE spherelet::core spherelet_warnings)
  target_compile_options(spherelet_${probe} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-falign-loops=64>)
endforeach()

# Issue 16's measurement: how nearly each lifting rule's wavelet integrals vanish, level by level,
# measured on finer levels than the rules' own quadrature (docs/core.md, "The lifting rules").
add_executable(spherelet_lifting_integrals_bench lifting_integrals_bench.cpp)
target_link_libraries(spherelet_lifting_integrals_bench PRIVATE spherelet::core spherelet_warnings)

# How deep a forest must go for the source: flat triangles at each level against the raster's
# samples (docs/benchmarks.md, "How deep the source needs").
add_executable(spherelet_source_depth source_depth.cpp)
target_link_libraries(spherelet_source_depth PRIVATE spherelet::core spherelet::ingest
                                                     spherelet_warnings)

# What refinement below the base level to a tolerance costs on a raster (docs/benchmarks.md,
# "Refined to a tolerance").
add_executable(spherelet_source_refinement source_refinement_bench.cpp)
target_link_libraries(spherelet_source_refinement PRIVATE spherelet::core spherelet::store
                                                          spherelet::ingest spherelet_warnings)

# Issue 17's targets: a Terrarium tile synthesised and encoded, and points in bulk, on a forest.
add_executable(spherelet_tile_bench tile_bench.cpp)
target_link_libraries(spherelet_tile_bench PRIVATE spherelet::server benchmark::benchmark
                                                   spherelet_warnings)

# Issue 17's pyramid: GDAL's Terrarium tiles (warp + PNG driver) against spherelet's, per zoom.
find_package(GDAL 3 REQUIRED)
add_executable(spherelet_gdal_pyramid gdal_pyramid.cpp)
target_link_libraries(spherelet_gdal_pyramid PRIVATE spherelet::server GDAL::GDAL spherelet_warnings)
