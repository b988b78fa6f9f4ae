# glean-bench: Google Benchmark figures for the README.
add_executable(glean-bench baseline_bench.cc train_epoch_bench.cc plan_bench.cc)
target_link_libraries(glean-bench PRIVATE glean::models glean::model_io benchmark::benchmark glean::warnings)
target_compile_definitions(glean-bench PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
