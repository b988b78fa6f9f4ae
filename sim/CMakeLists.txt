# The 17-dim frame of the arm task (layout.h): constants only, for whoever speaks in frames.
add_library(glean_sim_layout INTERFACE)
add_library(glean::sim_layout ALIAS glean_sim_layout)
target_include_directories(glean_sim_layout INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_sim_layout INTERFACE Eigen3::Eigen)
if(NOT GLEAN_BUILD_SIM)
  return()
endif()

# The ODE simulation of the paper's arm task (physics: ODE + Eigen + abseil + base, no gRPC, no
# proto, no models) and the glean-sim tool.
find_package(absl REQUIRED COMPONENTS flags flags_parse)

add_library(glean_sim
  arm_model.cc
  demonstrator.cc
  episode.cc
  ik.cc
  ode_handles.cc
  render.cc
  report.cc
  scene.cc
  sequence_generator.cc
  servo.cc
  simulation.cc
)
add_library(glean::sim ALIAS glean_sim)
target_include_directories(glean_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_sim
  # PUBLIC: public headers hold Eigen types and ODE handles; Eigen users share the vector width.
  PUBLIC glean::base Eigen3::Eigen PkgConfig::ODE absl::status absl::statusor absl::strings
         absl::str_format glean::native
  PRIVATE glean::warnings)
target_compile_options(glean_sim PRIVATE -O2)

# The commands of glean-sim. Only this tool links glean::models (its codec and .npy writer), for
# the dataset files.
add_library(glean_sim_tool
  arm_dataset.cc
  generate_command.cc
  render_command.cc
  replay_command.cc
)
target_include_directories(glean_sim_tool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_sim_tool
  PUBLIC glean::sim glean::models glean::base absl::status absl::statusor absl::strings
         absl::str_format absl::time
  PRIVATE glean::warnings)

add_subdirectory(service)

add_executable(glean-sim sim_main.cc)
target_link_libraries(glean-sim PRIVATE glean_sim_tool glean_sim_service absl::flags
                      absl::flags_parse glean::warnings)
target_compile_definitions(glean-sim PRIVATE GLEAN_VERSION="${PROJECT_VERSION}")

if(GLEAN_BUILD_TESTS)
  add_executable(sim_test
    arm_dataset_test.cc
    arm_model_test.cc
    concurrency_test.cc
    demonstrator_test.cc
    episode_test.cc
    render_test.cc
    scene_test.cc
  )
  target_link_libraries(sim_test PRIVATE glean_sim_tool glean::sim glean::warnings glean::native
                        GTest::gtest_main)
  gtest_discover_tests(sim_test PROPERTIES TIMEOUT 120)
endif()
