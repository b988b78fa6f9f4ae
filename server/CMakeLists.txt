# glean-server: the model repository, the Planner and PlannerAdmin services, scheduling and
# metrics (glean::server), and the daemon.
glean_library(server
  SOURCES admin_service.cc control_call.cc control_sessions.cc memory_trimmer.cc model_repository.cc
          plan_call.cc planner_daemon.cc planner_proto.cc
          planner_service.cc server_metrics.cc
  PUBLIC glean::models glean::model_io glean::grpc_services glean::rpc glean::base gRPC::grpc++
         prometheus-cpp::core absl::status absl::statusor absl::strings absl::synchronization
         absl::time
  PRIVATE absl::str_format)

glean_executable(glean-server
  SOURCES server_main.cc
  LIBS glean::server glean::rpc glean::flags CLI11::CLI11)

glean_test(server_unit_test
  SOURCES model_repository_test.cc planner_daemon_test.cc planner_proto_test.cc
  LIBS glean::server glean::model_io glean::grpc_services glean::base absl::strings
  TIMEOUT 300)
