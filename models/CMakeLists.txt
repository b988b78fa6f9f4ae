# The numerical core: PV-RNN kernels, BPTT, Adam, training, planning, generation, codecs and
# readers. Eigen + abseil + base only: no gRPC, no generated proto code
# (scripts/check_includes.sh).
glean_library(models
  SOURCES autoregressive_kernel.cc autoregressive_planner.cc autoregressive_trainer.cc codec.cc csv.cc
          dataset.cc generator.cc look_ahead.cc motor_inputs.cc network_spec.cc noise.cc npy.cc
          online_planner.cc plan_options_request.cc
          plan.cc plan_frames.cc plan_loop.cc pvrnn_kernel.cc pvrnn_planner.cc pvrnn_trainer.cc
          train_loop.cc training.cc warm_start.cc
  # PUBLIC: every user of Eigen types must be compiled for the same vector width, or Eigen's
  # aligned allocations and struct layouts differ between translation units.
  PUBLIC glean::base Eigen3::Eigen absl::status absl::statusor absl::strings absl::span
         glean::native
  OPTIMIZE -O3)
# The kernels are the slowest files to compile by far: merged into one unity source they would
# make one file that the whole build waits for.
set_source_files_properties(autoregressive_kernel.cc pvrnn_kernel.cc
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_subdirectory(io)

glean_test(models_test
  SOURCES autoregressive_gradient_test.cc autoregressive_planner_test.cc autoregressive_trainer_test.cc
          codec_test.cc csv_test.cc dataset_test.cc npy_test.cc online_gradient_test.cc
          pvrnn_golden_test.cc
          pvrnn_gradient_test.cc pvrnn_trainer_test.cc warm_start_test.cc kernel_rows_test.cc
  LIBS glean::models glean::native)
