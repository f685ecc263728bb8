# The `spherelet` command (docs/design.md, "Commands").
find_package(nlohmann_json 3 REQUIRED)
add_executable(spherelet main.cpp build_progress.cpp demo.cpp experiment.cpp export_command.cpp forest_commands.cpp
                         serve.cpp)
target_include_directories(spherelet PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spherelet PRIVATE spherelet::service spherelet::ingest spherelet::experiments spherelet::server
                                        CLI11::CLI11 nlohmann_json::nlohmann_json spherelet_warnings)

# `spherelet serve` alone, without GDAL or the experiments: the container image's binary.
add_executable(spherelet-serve serve_main.cpp serve.cpp)
target_include_directories(spherelet-serve PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spherelet-serve PRIVATE spherelet::server CLI11::CLI11
                                              spherelet_warnings)
