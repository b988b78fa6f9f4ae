# The C++ client library of glean-server and glean-sim (glean::client): StatusOr API, progress
# callbacks, no gRPC or protobuf types in its headers.
add_library(glean_client planner_client.cc simulator_client.cc)
add_library(glean::client ALIAS glean_client)
target_include_directories(glean_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_client
  PUBLIC absl::status absl::statusor absl::time
  PRIVATE glean::grpc_services gRPC::grpc++ absl::strings glean::warnings)
