# The SimulatorService of glean-sim: the gRPC side of the simulator (docs/architecture.md: sim
# service -> sim physics, proto, rpc). simulator_proto.cc is the one file that sees both.
glean_library(sim_service
  SOURCES episode_log.cc episode_stream.cc sim_daemon.cc sim_metrics.cc simulator_proto.cc simulator_service.cc
  PUBLIC glean::sim glean::grpc_services glean::rpc glean::base gRPC::grpc++
         prometheus-cpp::core absl::status absl::statusor absl::time absl::synchronization
  PRIVATE absl::strings)
