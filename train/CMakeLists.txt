# The training job (glean::train): a config and its data in, the epochs with checkpoints, resume
# and stop handling, the model file out. `glean train` and a sweep's trials run it.
glean_library(train
  SOURCES train_job.cc train_outputs.cc
  PUBLIC glean::models glean::model_io glean::base absl::status absl::statusor
  PRIVATE absl::strings absl::str_format absl::time
  DEFINES GLEAN_VERSION="${PROJECT_VERSION}")
