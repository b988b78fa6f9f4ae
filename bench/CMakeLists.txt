# glean-bench: Google Benchmark figures for docs/performance.md.
glean_executable(glean-bench
  SOURCES bench_main.cc baseline_bench.cc train_epoch_bench.cc plan_bench.cc
          baseline_models_bench.cc control_step_bench.cc
  LIBS glean::models glean::model_io glean::base benchmark::benchmark)
target_compile_definitions(glean-bench PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET glean_sim)
  target_sources(glean-bench PRIVATE sim_bench.cc)
  target_link_libraries(glean-bench PRIVATE glean::sim)
endif()

# glean-load-bench: a bounded load run against the real glean-server on loopback.
glean_executable(glean-load-bench
  SOURCES server_load_bench.cc
  LIBS glean::client glean::models glean::model_io glean::base absl::flags absl::flags_parse)
target_compile_definitions(glean-load-bench PRIVATE
  GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(glean-load-bench glean-server)

# glean-sim-step-bench: stepped-episode step latency over loopback, unpaced and --real_time.
if(TARGET glean_sim)
  glean_executable(glean-sim-step-bench
    SOURCES sim_step_bench.cc
    LIBS glean::client glean::sim_tool glean::base absl::flags absl::flags_parse absl::time)
  target_compile_definitions(glean-sim-step-bench PRIVATE
    GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(glean-sim-step-bench glean-sim)
endif()
