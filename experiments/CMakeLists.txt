# The paper's experiments (glean::experiments): the 2D branching task on local model files, the
# arm task against glean-server and glean-sim, their reports and SVG plots.
add_library(glean_experiments
  arm_experiment.cc
  arm_look_ahead.cc
  arm_plots.cc
  arm_report.cc
  arm_runs.cc
  branching_experiment.cc
  branching_report.cc
  branching_task.cc
  paper_values.cc
  report_json.cc
  svg_plot.cc
)
add_library(glean::experiments ALIAS glean_experiments)
target_include_directories(glean_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_experiments
  # PUBLIC: the headers speak in client, models and frame-layout types; report_json.h takes any
  # protobuf message.
  PUBLIC glean::client glean::models glean::sim_layout glean::base protobuf::libprotobuf
         absl::status absl::statusor absl::strings
  PRIVATE glean::model_io glean::proto absl::str_format absl::synchronization absl::time glean::warnings)

if(GLEAN_BUILD_TESTS)
  add_executable(experiments_test arm_runs_test.cc paper_values_test.cc report_json_test.cc)
  target_link_libraries(experiments_test PRIVATE glean::experiments glean::proto glean::warnings
                        GTest::gtest_main)
  gtest_discover_tests(experiments_test)
endif()
