# fuzz/: libFuzzer targets (SPHERELET_FUZZ=ON, clang only; the asan-ubsan preset turns it on, so
# they run under AddressSanitizer and UndefinedBehaviorSanitizer). One executable per parser of
# untrusted input; each has a seed corpus in fuzz/corpus/NAME. Every target is also a short CTest
# smoke run (SPHERELET_FUZZ_SMOKE_SECONDS each); docs/reliability.md gives the long-run command.
set(SPHERELET_FUZZ_SMOKE_SECONDS 10 CACHE STRING "Seconds of each fuzz target's CTest smoke run")

function(spherelet_fuzz_target name)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE ${ARGN} spherelet_warnings)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  # New inputs go to the first folder (in the build tree), never into the seeds in the tree.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz.${name}
           COMMAND ${name}_fuzz -max_total_time=${SPHERELET_FUZZ_SMOKE_SECONDS} -timeout=60
                   -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=${work}/
                   ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endfunction()

find_package(ZLIB REQUIRED)
spherelet_fuzz_target(triangle_name spherelet::core)
spherelet_fuzz_target(coefficient_codec spherelet::core)
spherelet_fuzz_target(forest_file spherelet::store ZLIB::ZLIB)
spherelet_fuzz_target(query spherelet::server)

# The router and Beast's request parser, without sockets: the session's own parsing limits, then
# handle_request and every body it produces (server/src is private to the server otherwise).
find_package(Boost 1.74 REQUIRED)
spherelet_fuzz_target(http_router spherelet::server Boost::headers)
target_include_directories(http_router_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
target_compile_definitions(http_router_fuzz PRIVATE BOOST_ASIO_NO_DEPRECATED)
