add_library(glean_base
  atomic_file.cc
  progress_line.cc
  thread_pool.cc
  work_queue.cc
)
add_library(glean::base ALIAS glean_base)
target_include_directories(glean_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glean_base
  PUBLIC absl::status absl::statusor absl::strings absl::synchronization absl::time Threads::Threads
  PRIVATE glean::warnings)

if(GLEAN_BUILD_TESTS)
  add_executable(base_test atomic_file_test.cc thread_pool_test.cc counter_rng_test.cc
    work_queue_test.cc)
  target_link_libraries(base_test PRIVATE glean::base glean::warnings GTest::gtest_main)
  gtest_discover_tests(base_test)
endif()
