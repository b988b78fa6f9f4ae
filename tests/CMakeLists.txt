# Integration tests: they run the real binaries from build/bin.
add_executable(cli_test cli_test.cc)
target_link_libraries(cli_test PRIVATE glean::model_io glean::base glean::warnings GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE
  GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(cli_test glean)
gtest_discover_tests(cli_test PROPERTIES TIMEOUT 300)

# GLean planning with the shipped 2D models.
add_executable(planner_test planner_test.cc)
target_link_libraries(planner_test PRIVATE glean::model_io glean::warnings GTest::gtest_main)
target_compile_definitions(planner_test PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(planner_test PROPERTIES TIMEOUT 300)
