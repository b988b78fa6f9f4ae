# Meta-prior sweeps (glean::sweep): the grid, the validation split and the sweep's directory,
# validation scoring, the winner, the report, the local and Slurm backends, installing the
# winner, and one trial's job (training, then scoring), which `glean sweep-trial` runs.
glean_library(sweep
  SOURCES install.cc local_backend.cc selection.cc sim_score.cc slurm_backend.cc sweep_grid.cc
          sweep_directory.cc
          sweep_report.cc trial_job.cc trial_runner.cc validation_score.cc
  PUBLIC glean::proto glean::models glean::base absl::status absl::statusor absl::time
  PRIVATE glean::train glean::model_io glean::experiments glean::client OpenSSL::Crypto
          absl::strings absl::str_format)

glean_test(sweep_test
  SOURCES sweep_grid_test.cc sweep_directory_test.cc selection_test.cc slurm_backend_test.cc
  LIBS glean::sweep glean::proto glean::model_io glean::base)
