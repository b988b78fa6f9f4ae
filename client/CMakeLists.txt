# The C++ client library of glean-server (glean::client) and the glean CLI.
find_package(absl REQUIRED COMPONENTS flags flags_parse)

add_library(glean_client planner_client.cc simulator_client.cc)
add_library(glean::client ALIAS glean_client)
target_include_directories(glean_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_client
  PUBLIC absl::status absl::statusor absl::time
  PRIVATE glean::grpc_services gRPC::grpc++ absl::strings glean::warnings)

add_library(glean_cli
  arm_experiment.cc
  arm_look_ahead.cc
  arm_report.cc
  arm_runs.cc
  branching_experiment.cc
  branching_report.cc
  branching_task.cc
  dim_list.cc
  generate_command.cc
  plan_command.cc
  progress.cc
  remote_plan_command.cc
  svg_plot.cc
  train_command.cc
)
target_include_directories(glean_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_cli
  PUBLIC glean::client glean::models glean::model_io glean::base absl::status absl::statusor absl::strings
         absl::str_format absl::time
  PRIVATE glean::warnings)
target_compile_definitions(glean_cli PRIVATE GLEAN_VERSION="${PROJECT_VERSION}")

add_executable(glean glean_main.cc)
target_link_libraries(glean PRIVATE glean_cli absl::flags absl::flags_parse glean::warnings)

if(GLEAN_BUILD_TESTS)
  add_executable(client_test arm_runs_test.cc dim_list_test.cc)
  target_link_libraries(client_test PRIVATE glean_cli glean::warnings GTest::gtest_main)
  gtest_discover_tests(client_test)
endif()
