# abseil-only helpers (glean::base): status macros, atomic files, the progress line, the thread
# pool, the work queue, the counter RNG, the log and quoting of client strings.
glean_library(base
  SOURCES atomic_file.cc log.cc progress_line.cc quote.cc thread_pool.cc work_queue.cc
  PUBLIC absl::status absl::statusor absl::strings absl::synchronization absl::time
         Threads::Threads)

glean_test(base_test
  SOURCES atomic_file_test.cc log_test.cc thread_pool_test.cc counter_rng_test.cc work_queue_test.cc
  LIBS glean::base)
