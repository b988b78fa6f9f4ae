# Generated protobuf code for the model file, training configs and (later) the services.
add_library(glean_proto
  glean/v1/model.proto
)
add_library(glean::proto ALIAS glean_proto)
target_include_directories(glean_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(glean_proto PUBLIC protobuf::libprotobuf)
protobuf_generate(
  TARGET glean_proto
  LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
