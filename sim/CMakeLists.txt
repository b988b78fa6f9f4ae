# The 17-dim frame of the arm task (arm_frame.h): constants only, for whoever speaks in frames.
glean_library(sim_arm_frame HEADERS arm_frame.h PUBLIC Eigen3::Eigen)
if(NOT GLEAN_BUILD_SIM)
  return()
endif()

# The ODE simulation of the paper's arm task (physics: ODE + Eigen + abseil + base, no gRPC, no
# proto, no models) and the glean-sim tool.
glean_library(sim
  HEADERS arm_model.h demonstrator.h episode.h ik.h ode_handles.h render.h report.h scene.h
          sequence_generator.h servo.h simulation.h stepped_episode.h
  SOURCES arm_model.cc demonstrator.cc episode.cc ik.cc ode_handles.cc render.cc report.cc stepped_episode.cc
          scene.cc sequence_generator.cc servo.cc simulation.cc
  # PUBLIC: public headers hold Eigen types and ODE handles; Eigen users share the vector width.
  PUBLIC glean::sim_arm_frame glean::base Eigen3::Eigen PkgConfig::ODE absl::status absl::statusor
         absl::strings absl::str_format glean::native
  OPTIMIZE -O2)

# The commands of glean-sim. Only this tool links glean::models (its codec and .npy writer), for
# the dataset files.
glean_library(sim_tool
  HEADERS arm_dataset.h generate_command.h render_command.h replay_command.h
  SOURCES arm_dataset.cc generate_command.cc render_command.cc replay_command.cc
  PUBLIC glean::sim glean::models glean::base absl::status absl::statusor absl::strings
         absl::str_format absl::time)

add_subdirectory(service)

# Each subcommand declares its own flags: dataset_flags.cc (generate, replay, render) and
# serve_flags.cc (serve, with the flags both daemons share).
glean_executable(glean-sim
  SOURCES sim_main.cc sim_flags.cc dataset_flags.cc serve_flags.cc
  LIBS glean::sim_tool glean::sim_service glean::rpc glean::flags CLI11::CLI11)

glean_test(sim_test
  SOURCES arm_dataset_test.cc arm_model_test.cc concurrency_test.cc demonstrator_test.cc
          episode_test.cc render_test.cc scene_test.cc
          stepped_episode_test.cc
  LIBS glean::sim_tool glean::sim glean::native
  TIMEOUT 120)
