# glean-server: the model repository, the Planner and PlannerAdmin services, scheduling and
# metrics (glean::server), and the daemon.
add_library(glean_server
  admin_service.cc
  model_repository.cc
  plan_call.cc
  planner_daemon.cc
  planner_proto.cc
  planner_service.cc
  server_metrics.cc
)
add_library(glean::server ALIAS glean_server)
target_include_directories(glean_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_server
  PUBLIC glean::models glean::model_io glean::grpc_services glean::rpc glean::base gRPC::grpc++
         prometheus-cpp::core absl::status absl::statusor absl::strings absl::synchronization
         absl::time
  PRIVATE absl::str_format glean::warnings)

add_executable(glean-server server_main.cc)
target_link_libraries(glean-server PRIVATE glean_server absl::flags absl::flags_parse
                      glean::warnings)
target_compile_definitions(glean-server PRIVATE GLEAN_VERSION="${PROJECT_VERSION}")
