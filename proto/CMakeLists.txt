# Generated protobuf code: the model file and training configs (glean::proto), and the gRPC
# services with their messages (glean::grpc_services), with a copy of gRPC's health service for
# clients (the daemons serve gRPC's own implementation).
add_library(glean_proto
  glean/v1/model.proto
  glean/v1/report.proto
  glean/v1/sweep.proto
)
add_library(glean::proto ALIAS glean_proto)
target_include_directories(glean_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(glean_proto PUBLIC protobuf::libprotobuf)
protobuf_generate(
  TARGET glean_proto
  LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Every generated file defines the same file-level statics (schemas, file_level_metadata), so
# generated code is never merged into unity sources.
set_target_properties(glean_proto PROPERTIES UNITY_BUILD OFF)

set(GLEAN_SERVICE_PROTOS glean/v1/planner.proto glean/v1/simulator.proto grpc/health/v1/health.proto)
add_library(glean_grpc_services ${GLEAN_SERVICE_PROTOS})
add_library(glean::grpc_services ALIAS glean_grpc_services)
target_include_directories(glean_grpc_services PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(glean_grpc_services PUBLIC glean::proto gRPC::grpc++)
set_target_properties(glean_grpc_services PROPERTIES UNITY_BUILD OFF)
protobuf_generate(
  TARGET glean_grpc_services
  LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(
  TARGET glean_grpc_services
  LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
