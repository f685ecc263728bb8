# GDAL: the tests read rasters through it as their independent reference (gdal_grid.h).
find_package(GDAL 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)
# Helpers shared by the suites (param_names.h), included by their bare names.
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

# One test file per header: tests/core/foo_test.cpp tests core/include/spherelet/core/foo.h.
file(GLOB SPHERELET_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp)
add_executable(spherelet_core_tests ${SPHERELET_CORE_TESTS})
target_link_libraries(spherelet_core_tests PRIVATE spherelet::core GTest::gtest GTest::gtest_main
                                                   GTest::gmock spherelet_warnings)
gtest_discover_tests(spherelet_core_tests DISCOVERY_TIMEOUT 60)

# tests/store/foo_test.cpp tests store/include/spherelet/store/foo.h.
find_package(ZLIB REQUIRED)
file(GLOB SPHERELET_STORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/store/*_test.cpp)
add_executable(spherelet_store_tests ${SPHERELET_STORE_TESTS})
target_link_libraries(spherelet_store_tests PRIVATE spherelet::store ZLIB::ZLIB GTest::gtest GTest::gtest_main
                                                    spherelet_warnings)
gtest_discover_tests(spherelet_store_tests DISCOVERY_TIMEOUT 60)

# tests/service/foo_test.cpp tests service/include/spherelet/service/foo.h.
file(GLOB SPHERELET_SERVICE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*_test.cpp)
add_executable(spherelet_service_tests ${SPHERELET_SERVICE_TESTS})
# deep_surface_test.cpp builds etopo60 through ingest and reads it back through GDAL itself.
target_link_libraries(spherelet_service_tests PRIVATE spherelet::service spherelet::ingest
                                                      GDAL::GDAL GTest::gtest GTest::gtest_main
                                                      spherelet_warnings)
gtest_discover_tests(spherelet_service_tests DISCOVERY_TIMEOUT 60)

# tests/ingest/foo_test.cpp tests ingest/include/spherelet/ingest/foo.h, on rasters it writes with
# GDAL and on Debian's ETOPO files.
file(GLOB SPHERELET_INGEST_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ingest/*_test.cpp)
add_executable(spherelet_ingest_tests ${SPHERELET_INGEST_TESTS})
target_link_libraries(spherelet_ingest_tests PRIVATE spherelet::ingest GDAL::GDAL GTest::gtest
                                                     GTest::gtest_main spherelet_warnings)
gtest_discover_tests(spherelet_ingest_tests DISCOVERY_TIMEOUT 60)

# tests/experiments/foo_test.cpp tests experiments/include/spherelet/experiments/foo.h;
# experiment_command_test.cpp runs `spherelet experiment` (cli/experiment.cpp) itself.
file(GLOB SPHERELET_EXPERIMENT_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/experiments/*_test.cpp)
add_executable(spherelet_experiment_tests ${SPHERELET_EXPERIMENT_TESTS})
target_link_libraries(spherelet_experiment_tests PRIVATE spherelet::experiments GTest::gtest
                                                         GTest::gtest_main spherelet_warnings)
add_dependencies(spherelet_experiment_tests spherelet)
target_compile_definitions(spherelet_experiment_tests PRIVATE SPHERELET_CLI="$<TARGET_FILE:spherelet>")
gtest_discover_tests(spherelet_experiment_tests DISCOVERY_TIMEOUT 60)

# tests/cli/foo_test.cpp tests cli/foo.h by running the built `spherelet` itself.
file(GLOB SPHERELET_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
add_executable(spherelet_cli_tests ${SPHERELET_CLI_TESTS} ${PROJECT_SOURCE_DIR}/cli/build_progress.cpp)
target_include_directories(spherelet_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/cli)
# export_command_test.cpp reads the exported GeoTIFFs and the raster back through GDAL itself.
target_link_libraries(spherelet_cli_tests PRIVATE spherelet::store CLI11::CLI11
                                                  nlohmann_json::nlohmann_json GDAL::GDAL
                                                  GTest::gtest GTest::gtest_main spherelet_warnings)
add_dependencies(spherelet_cli_tests spherelet spherelet-synthetic-dem)
target_compile_definitions(spherelet_cli_tests PRIVATE SPHERELET_CLI="$<TARGET_FILE:spherelet>"
                                                      SPHERELET_SYNTHETIC_DEM="$<TARGET_FILE:spherelet-synthetic-dem>"
                                                      SPHERELET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(spherelet_cli_tests DISCOVERY_TIMEOUT 60)

# tests/server/: the HTTP server, unit and integration (the real server on loopback).
add_subdirectory(server)

# tests/docker/: nginx from compose.yaml in front of two replicas, on loopback.
add_subdirectory(docker)

# tests/web-client/: the web client's synthesis core (web-client/wasm/), native; then the Node
# test (web-client/tests/synthesis/) that checks the WebAssembly build of the same core against the native
# tool on a real server's region stream.
# web-client/source_promise_test.cpp: the promise against the source end to end (a raster read by
# GDAL, the service's regions, what the client core draws).
add_executable(spherelet_client_tests web-client/client_core_test.cpp
                                      web-client/source_promise_test.cpp)
target_link_libraries(spherelet_client_tests PRIVATE spherelet::client spherelet::service
                                                     spherelet::ingest GDAL::GDAL GTest::gtest
                                                     GTest::gtest_main spherelet_warnings)
gtest_discover_tests(spherelet_client_tests DISCOVERY_TIMEOUT 60)
if(SPHERELET_CLIENT_WASM)
  find_program(SPHERELET_NODE node REQUIRED)
  add_test(NAME web_client.synthesis
           COMMAND ${SPHERELET_NODE} --test ${PROJECT_SOURCE_DIR}/web-client/tests/synthesis/synthesis.test.mjs
                   ${PROJECT_SOURCE_DIR}/web-client/tests/synthesis/triangle-name.test.mjs)
  set_tests_properties(
    web_client.synthesis
    PROPERTIES ENVIRONMENT
               "SPHERELET=$<TARGET_FILE:spherelet>;SPHERELET_CLIENT=$<TARGET_FILE:spherelet-client>;SPHERELET_CLIENT_WASM=${SPHERELET_CLIENT_WASM}"
               TIMEOUT 300)
else()
  # No WebAssembly core (no em++, or SPHERELET_WASM=OFF as the sanitizer presets set it): the test
  # is not silently missing but reported as skipped, with the reason in its output. CI cannot get
  # here: the ci preset sets SPHERELET_REQUIRE_WASM, which fails the configure instead
  # (CMakeLists.txt).
  if(SPHERELET_WASM)
    set(SPHERELET_WASM_SKIP_WHY "em++ was not found at configure time (apt-get install emscripten)")
  else()
    set(SPHERELET_WASM_SKIP_WHY "SPHERELET_WASM is OFF")
  endif()
  string(CONCAT SPHERELET_WASM_SKIP_MESSAGE
         "web_client.synthesis skipped: ${SPHERELET_WASM_SKIP_WHY}, so no WebAssembly client "
         "core was built and its synthesis is not checked against the native one")
  add_test(NAME web_client.synthesis COMMAND sh -c "echo \"$0\"; exit 77"
                                             "${SPHERELET_WASM_SKIP_MESSAGE}")
  set_tests_properties(web_client.synthesis PROPERTIES SKIP_RETURN_CODE 77)
endif()

# tests/layers/: the layer check (scripts/check-layers.py, docs/design.md "Layers") on the tree
# itself, and its own tests on small trees with planted violations.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers.IncludesFollowTheArrows
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-layers.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME layers.CheckLayersFindsEachKindOfViolation
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers_test.py)

# `spherelet serve` with several forests as a process: SIGHUP reloads, bad --forest flags refused.
add_test(NAME cli.ServeSeveralForestsAndReloadOnSighup
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/serve_forests_test.sh $<TARGET_FILE:spherelet>)
set_tests_properties(cli.ServeSeveralForestsAndReloadOnSighup PROPERTIES TIMEOUT 120)
# scripts/split-build.sh under GNU parallel, and docker/k8s/split-build.yaml's consistency.
add_test(NAME cli.SplitBuildUnderGnuParallelIsTheSingleBuild
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/split_build_test.sh $<TARGET_FILE:spherelet>)
set_tests_properties(cli.SplitBuildUnderGnuParallelIsTheSingleBuild PROPERTIES TIMEOUT 120)
