# The glean command-line tool: its commands (glean::cli) and the binary that parses the flags and
# dispatches to them.
find_package(absl REQUIRED COMPONENTS flags flags_parse)

add_library(glean_cli
  dim_list.cc
  generate_command.cc
  local_plan_backend.cc
  plan_command.cc
  plan_files.cc
  remote_plan_backend.cc
  train_command.cc
)
add_library(glean::cli ALIAS glean_cli)
target_include_directories(glean_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_cli
  PUBLIC glean::client glean::models glean::base absl::status absl::statusor absl::strings
         absl::time
  PRIVATE glean::experiments glean::model_io glean::proto absl::str_format glean::warnings)
target_compile_definitions(glean_cli PRIVATE GLEAN_VERSION="${PROJECT_VERSION}")

add_executable(glean glean_main.cc)
target_link_libraries(glean PRIVATE glean::cli glean::experiments absl::flags absl::flags_parse
                      glean::warnings)

if(GLEAN_BUILD_TESTS)
  add_executable(cli_unit_test dim_list_test.cc)
  target_link_libraries(cli_unit_test PRIVATE glean::cli glean::warnings GTest::gtest_main)
  gtest_discover_tests(cli_unit_test)
endif()
