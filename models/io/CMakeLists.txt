# The one place that converts between glean's proto messages and the models' own types: model
# files, training configs and checkpoints. It validates everything it reads.
glean_library(model_io
  SOURCES architecture_proto.cc model_file.cc text_proto.cc train_config.cc
  PUBLIC glean::models absl::status absl::statusor
  PRIVATE glean::proto OpenSSL::Crypto)

glean_test(model_io_test
  SOURCES model_file_test.cc train_config_test.cc
  LIBS glean::model_io glean::proto)
