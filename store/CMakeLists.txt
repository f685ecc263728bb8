# spherelet::store: the forest file (docs/format.md): building its content, writing it atomically,
# mapping and checking it, and reading coefficients back (core + zlib for the CRCs).
file(GLOB SPHERELET_STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(spherelet_store ${SPHERELET_STORE_SOURCES})
add_library(spherelet::store ALIAS spherelet_store)
target_include_directories(spherelet_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
target_link_libraries(spherelet_store PUBLIC spherelet::core PRIVATE ZLIB::ZLIB Threads::Threads
                                                                     spherelet_warnings)
target_compile_features(spherelet_store PUBLIC cxx_std_20)
