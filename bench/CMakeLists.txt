# glean-bench: Google Benchmark figures for the README.
add_executable(glean-bench baseline_bench.cc train_epoch_bench.cc plan_bench.cc baseline_models_bench.cc)
target_link_libraries(glean-bench PRIVATE glean::models glean::model_io benchmark::benchmark glean::warnings)
target_compile_definitions(glean-bench PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET glean_sim)
  target_sources(glean-bench PRIVATE sim_bench.cc)
  target_link_libraries(glean-bench PRIVATE glean::sim)
endif()

# glean-load-bench: a bounded load run against the real glean-server on loopback.
add_executable(glean-load-bench server_load_bench.cc)
target_link_libraries(glean-load-bench PRIVATE glean::client glean::models glean::model_io
                      glean::base absl::flags absl::flags_parse glean::warnings)
target_compile_definitions(glean-load-bench PRIVATE
  GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(glean-load-bench glean-server)
