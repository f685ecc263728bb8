# The `spherelet` command (../shared/DESIGN.md, "Commands").
add_executable(spherelet main.cpp demo.cpp experiment.cpp)
target_include_directories(spherelet PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spherelet PRIVATE spherelet::core spherelet::experiments CLI11::CLI11
                                        spherelet_warnings)
