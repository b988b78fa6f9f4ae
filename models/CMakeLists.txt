# The numerical core: PV-RNN kernels, BPTT, Adam, training, generation, codecs and readers.
# Eigen + abseil + base only: no gRPC, no generated proto code.
add_library(glean_models
  codec.cc
  csv.cc
  dataset.cc
  network_spec.cc
  npy.cc
  pvrnn_kernel.cc
)
add_library(glean::models ALIAS glean_models)
target_include_directories(glean_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_models
  PUBLIC glean::base Eigen3::Eigen absl::status absl::statusor absl::strings
  PRIVATE glean::warnings glean::native)
target_compile_options(glean_models PRIVATE -O3)


if(GLEAN_BUILD_TESTS)
  add_executable(models_test
    pvrnn_golden_test.cc
  )
  target_link_libraries(models_test PRIVATE glean::models glean::warnings glean::native GTest::gtest_main)
  target_compile_definitions(models_test PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(models_test)
endif()
