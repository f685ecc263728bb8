# spherelet::proto: the wire schema (docs/design.md, "Layers"): spherelet/v1/*.proto compiled
# by protoc into a static library, and nothing else.
find_package(Protobuf 3.21 REQUIRED)

file(GLOB SPHERELET_PROTO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spherelet/v1/*.proto)
add_library(spherelet_proto STATIC ${SPHERELET_PROTO_FILES})
add_library(spherelet::proto ALIAS spherelet_proto)
# Generated as spherelet/v1/patch.pb.h under the build tree, included as
# "spherelet/v1/patch.pb.h"; SYSTEM, so that warnings-as-errors skip protoc's own code.
protobuf_generate(TARGET spherelet_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(spherelet_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(spherelet_proto PUBLIC protobuf::libprotobuf)
set_target_properties(spherelet_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(spherelet_proto PUBLIC cxx_std_20)
