# The SimulatorService of glean-sim: the gRPC side of the simulator (design.md: sim service ->
# sim physics, proto). simulator_proto.cc is the one file that sees both.
add_library(glean_sim_service
  sim_daemon.cc
  sim_metrics.cc
  simulator_proto.cc
  simulator_service.cc
)
target_include_directories(glean_sim_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_sim_service
  PUBLIC glean::sim glean::grpc_services glean::rpc glean::base gRPC::grpc++
         prometheus-cpp::core absl::status absl::statusor absl::time absl::synchronization
  PRIVATE absl::strings glean::warnings)
