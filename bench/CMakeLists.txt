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
  LIBS glean::client glean::models glean::model_io glean::base glean::test_support absl::flags
       absl::flags_parse)
target_compile_definitions(glean-load-bench PRIVATE
  GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(glean-load-bench glean-server)

# The shipped arm test demonstrations as client scenes and plans, for the benches on glean-sim.
if(TARGET glean_sim)
  glean_library(bench_arm_episodes
    HEADERS soak/arm_episodes.h
    SOURCES soak/arm_episodes.cc
    PUBLIC glean::client absl::statusor
    PRIVATE glean::sim_tool absl::strings)
endif()

# glean-sim-step-bench: stepped-episode step latency over loopback, unpaced and --real_time.
if(TARGET glean_sim)
  glean_executable(glean-sim-step-bench
    SOURCES sim_step_bench.cc
    LIBS glean::bench_arm_episodes glean::client glean::sim_tool glean::base glean::test_support
         absl::flags absl::flags_parse absl::time)
  target_compile_definitions(glean-sim-step-bench PRIVATE
    GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(glean-sim-step-bench glean-sim)
endif()

# glean-soak: a long run against a real glean-server or glean-sim it starts itself; RSS, threads
# and outcomes per interval (docs/performance.md, "Soak"; scripts/soak.sh).
if(TARGET glean_sim)
  glean_library(soak_report
    HEADERS soak/soak_recorder.h soak/proc_status.h soak/soak_report.h
    SOURCES soak/soak_recorder.cc soak/proc_status.cc soak/soak_report.cc
    PUBLIC absl::status absl::statusor absl::synchronization
    PRIVATE absl::strings absl::str_format)
  glean_executable(glean-soak
    SUBDIRS soak
    SOURCES soak_main.cc soak/planner_streams.cc soak/sim_streams.cc
    LIBS glean::soak_report glean::bench_arm_episodes glean::client glean::base glean::test_support
         absl::flags
         absl::flags_parse absl::time)
  target_compile_definitions(glean-soak PRIVATE
    GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(glean-soak glean-server glean-sim)
endif()

# The soak tool itself: its verdict rules, and a few seconds of each target with 4 streams
# (no timing thresholds; the RSS limit is loose because six seconds are mostly warm-up).
if(TARGET glean-soak)
  glean_test(soak_report_test SOURCES soak/soak_report_test.cc LIBS glean::soak_report
             absl::strings)
  if(GLEAN_BUILD_TESTS)
    foreach(target planner sim)
      add_test(NAME soak_${target}_smoke
               COMMAND glean-soak --target=${target} --streams=4 --minutes=0.1
                       --report_every=2s --rss_growth_limit=1)
      set_tests_properties(soak_${target}_smoke PROPERTIES TIMEOUT 180)
    endforeach()
  endif()
endif()

# glean-fleet-bench: N control sessions stepped at a fixed frame rate on the real glean-server.
glean_executable(glean-fleet-bench
  SOURCES fleet_bench.cc
  LIBS glean::client glean::models glean::base glean::test_support absl::flags absl::flags_parse
       absl::synchronization absl::time)
target_compile_definitions(glean-fleet-bench PRIVATE
  GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(glean-fleet-bench glean-server)
if(GLEAN_BUILD_TESTS)
  # The bench's own run, small: two sessions of five frames on the 2D network.
  add_test(NAME fleet_bench_smoke
           COMMAND glean-fleet-bench --model=branching_intermediate --test=${PROJECT_SOURCE_DIR}/data/branching_path/test/path_2g_test_0_softmax10.csv
                   --sessions=1,2 --frames=5 --openings=2 --rate_hz=20)
  set_tests_properties(fleet_bench_smoke PROPERTIES TIMEOUT 300)
endif()
