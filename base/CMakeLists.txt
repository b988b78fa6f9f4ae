# abseil-only helpers (glean::base): status macros, atomic files, the progress line, the thread
# pool, the work queue, the counter RNG, the log and quoting of client strings, child processes,
# and the binaries' --version line and absl --help set-up.
glean_library(base
  SOURCES atomic_file.cc log.cc parse_flags.cc progress_line.cc quote.cc subprocess.cc
          thread_pool.cc version.cc work_queue.cc
  PUBLIC absl::status absl::statusor absl::strings absl::synchronization absl::time
         Threads::Threads
  PRIVATE absl::flags_parse absl::flags_usage absl::flags_usage_internal absl::flags_config)
# Only version.cc sees the version and revision, so a new revision recompiles one file.
set_source_files_properties(version.cc PROPERTIES COMPILE_DEFINITIONS
  "GLEAN_VERSION=\"${PROJECT_VERSION}\";GLEAN_REVISION=\"${GLEAN_REVISION}\"")

glean_test(base_test
  SOURCES atomic_file_test.cc log_test.cc thread_pool_test.cc counter_rng_test.cc work_queue_test.cc
          subprocess_test.cc
  LIBS glean::base)
