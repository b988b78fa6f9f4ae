# The one place that converts between glean's proto messages and the models' own types: model
# files, training configs and checkpoints. It validates everything it reads.
add_library(glean_model_io
  architecture_proto.cc
  model_file.cc
  train_config.cc
)
add_library(glean::model_io ALIAS glean_model_io)
target_link_libraries(glean_model_io
  PUBLIC glean::models absl::status absl::statusor
  PRIVATE glean::proto glean::warnings)

if(GLEAN_BUILD_TESTS)
  add_executable(model_io_test model_file_test.cc train_config_test.cc)
  target_link_libraries(model_io_test PRIVATE glean::model_io glean::proto glean::warnings GTest::gtest_main)
  target_compile_definitions(model_io_test PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(model_io_test)
endif()
