# The C++ client library of glean-server and glean-sim (glean::client): StatusOr API, progress
# callbacks, no gRPC or protobuf types in its public headers (client/internal/ holds the rest).
glean_library(client
  PRIVATE_SUBDIRS internal
  SOURCES control_session.cc episode_session.cc health_client.cc planner_client.cc
          simulator_client.cc internal/channel.cc internal/planner_convert.cc
          internal/sim_convert.cc
  PUBLIC absl::status absl::statusor absl::time
  PRIVATE glean::base glean::grpc_services gRPC::grpc++ absl::strings absl::str_format)
