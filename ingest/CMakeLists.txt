# spherelet::ingest: rasters in, samples out. GDAL stays here, out of the codec (core compiles to
# WebAssembly and must not depend on it).
find_package(GDAL 3 REQUIRED)
add_library(spherelet_ingest src/body.cpp src/raster.cpp src/raster_layers.cpp src/regional_source.cpp
            src/raster_sampler.cpp src/raster_samples.cpp)
add_library(spherelet::ingest ALIAS spherelet_ingest)
target_include_directories(spherelet_ingest PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(spherelet_ingest PUBLIC spherelet::core PRIVATE GDAL::GDAL spherelet_warnings)
