# tools/: programs for developers, built with everything (the tests use them).
# spherelet-synthetic-dem: deterministic synthetic DEMs of any size (synthetic_dem.cpp says how).
find_package(GDAL 3 REQUIRED)
find_package(CLI11 REQUIRED)
add_executable(spherelet-synthetic-dem synthetic_dem.cpp)
target_link_libraries(spherelet-synthetic-dem PRIVATE spherelet::ingest spherelet::core GDAL::GDAL
                                                      CLI11::CLI11 spherelet_warnings)
