# The glean command-line tool: its commands (glean::cli) and the binary that parses the flags and
# dispatches to them.
find_package(absl REQUIRED COMPONENTS flags flags_parse)

glean_library(cli
  SOURCES dim_list.cc generate_command.cc local_plan_backend.cc plan_command.cc plan_files.cc
          remote_plan_backend.cc train_command.cc
  PUBLIC glean::client glean::models glean::base absl::status absl::statusor absl::strings
         absl::time
  PRIVATE glean::experiments glean::model_io glean::proto absl::str_format
  DEFINES GLEAN_VERSION="${PROJECT_VERSION}")

glean_executable(glean
  SOURCES glean_main.cc
  LIBS glean::cli glean::experiments absl::flags absl::flags_parse)

glean_test(cli_unit_test SOURCES dim_list_test.cc LIBS glean::cli)
