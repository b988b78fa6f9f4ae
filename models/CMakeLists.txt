# The numerical core: PV-RNN kernels, BPTT, Adam, training, generation, codecs and readers.
# Eigen + abseil + base only: no gRPC, no generated proto code.
add_library(glean_models
  closed_loop_kernel.cc
  closed_loop_planner.cc
  closed_loop_trainer.cc
  codec.cc
  csv.cc
  dataset.cc
  generator.cc
  look_ahead.cc
  motor_inputs.cc
  network_spec.cc
  noise.cc
  npy.cc
  plan.cc
  plan_frames.cc
  plan_loop.cc
  pvrnn_kernel.cc
  pvrnn_planner.cc
  pvrnn_trainer.cc
  training.cc
)
add_library(glean::models ALIAS glean_models)
target_include_directories(glean_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_models
  # PUBLIC: every user of Eigen types must be compiled for the same vector width, or Eigen's
  # aligned allocations and struct layouts differ between translation units.
  PUBLIC glean::base Eigen3::Eigen absl::status absl::statusor absl::strings glean::native
  PRIVATE glean::warnings)
target_compile_options(glean_models PRIVATE -O3)

add_subdirectory(io)


if(GLEAN_BUILD_TESTS)
  add_executable(models_test
    closed_loop_gradient_test.cc
    closed_loop_planner_test.cc
    closed_loop_trainer_test.cc
    codec_test.cc
    csv_test.cc
    dataset_test.cc
    npy_test.cc
    pvrnn_golden_test.cc
    pvrnn_gradient_test.cc
    pvrnn_trainer_test.cc
  )
  target_link_libraries(models_test PRIVATE glean::models glean::warnings glean::native GTest::gtest_main)
  target_compile_definitions(models_test PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(models_test)
endif()
