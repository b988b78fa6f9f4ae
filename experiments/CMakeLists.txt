# The paper's experiments (glean::experiments): the 2D branching task on local model files, the
# arm task against glean-server and glean-sim, their reports and SVG plots.
glean_library(experiments
  SOURCES arm_cases.cc arm_closed_loop.cc arm_closed_loop_plot.cc arm_closed_loop_table.cc arm_experiment.cc
          arm_look_ahead.cc arm_perturbation.cc arm_plots.cc arm_report.cc arm_runs.cc
          arm_scoring.cc
          branching_experiment.cc branching_report.cc branching_task.cc paper_values.cc
          report_json.cc svg_plot.cc
  # PUBLIC: the headers speak in client, models and frame-layout types; report_json.h takes any
  # protobuf message.
  PUBLIC glean::client glean::models glean::sim_arm_frame glean::base protobuf::libprotobuf
         absl::status absl::statusor absl::strings
  PRIVATE glean::model_io glean::proto absl::str_format absl::synchronization absl::time)

glean_test(experiments_test
  SOURCES arm_closed_loop_table_test.cc arm_perturbation_test.cc arm_runs_test.cc
          paper_values_test.cc report_json_test.cc
  LIBS glean::experiments glean::proto)
