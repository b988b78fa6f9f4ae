# The glean command-line tool: its commands (glean::cli) and the binary that declares each
# subcommand's flags (CLI11, one *_flags.cc per subcommand) and runs them.
glean_library(cli
  SOURCES dim_list.cc generate_command.cc local_plan_backend.cc plan_command.cc plan_files.cc
          remote_plan_backend.cc sweep_command.cc
  PUBLIC glean::client glean::models glean::base absl::status absl::statusor absl::strings
         absl::time
  PRIVATE glean::experiments glean::sweep glean::server glean::model_io glean::proto
          glean::grpc_services absl::str_format)

glean_executable(glean
  SOURCES glean_main.cc command_line.cc connection_flags.cc defaults_flags.cc
          experiment_flags.cc generate_flags.cc health_flags.cc plan_flags.cc sweep_flags.cc train_flags.cc
  LIBS glean::cli glean::experiments glean::sweep glean::train glean::model_io glean::flags
       CLI11::CLI11)

glean_test(cli_unit_test SOURCES dim_list_test.cc LIBS glean::cli)
