# What both daemons share on the wire (glean::rpc): the gRPC server with health and reflection,
# the status conversion, the metrics endpoint, the serving notice and port file, the stop
# signals and the drain. Never depends on models/ or sim/.
add_library(glean_rpc
  drain.cc
  grpc_server.cc
  metrics.cc
  serving_notice.cc
  status.cc
  stop_signals.cc
)
add_library(glean::rpc ALIAS glean_rpc)
target_include_directories(glean_rpc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_rpc
  PUBLIC glean::base gRPC::grpc++ prometheus-cpp::core prometheus-cpp::pull absl::status
         absl::statusor absl::time
  PRIVATE gRPC::grpc++_reflection absl::strings glean::warnings)

if(GLEAN_BUILD_TESTS)
  add_executable(rpc_test
    drain_test.cc
    grpc_server_test.cc
    metrics_test.cc
    serving_notice_test.cc
    status_test.cc
    stop_signals_test.cc
  )
  target_link_libraries(rpc_test PRIVATE glean::rpc glean::grpc_services glean::base
                        absl::strings absl::synchronization glean::warnings GTest::gtest_main)
  gtest_discover_tests(rpc_test PROPERTIES TIMEOUT 120)
endif()
