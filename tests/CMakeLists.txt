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

add_executable(look_ahead_test look_ahead_test.cc)
target_link_libraries(look_ahead_test PRIVATE glean::model_io glean::warnings GTest::gtest_main)
target_compile_definitions(look_ahead_test PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(look_ahead_test PROPERTIES TIMEOUT 300)

# glean-server on loopback, through the generated stubs and the client library.
add_executable(server_test server_test.cc)
target_link_libraries(server_test PRIVATE glean::client glean::grpc_services glean::model_io
                      glean::base glean::warnings GTest::gtest_main)
target_compile_definitions(server_test PRIVATE
  GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(server_test glean-server)
gtest_discover_tests(server_test PROPERTIES TIMEOUT 300)

# The same API from outside: a Python grpcio client, health, reflection, and the metrics through
# prometheus_client's parser and promtool.
add_test(NAME planner_api_python
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/planner_api_test.py
    --server $<TARGET_FILE:glean-server>
    --model ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
    --proto_dir ${PROJECT_SOURCE_DIR}/proto
    --version ${PROJECT_VERSION})
set_tests_properties(planner_api_python PROPERTIES TIMEOUT 300)

# The independent numpy statement of the reference PV-RNN that docs/experiment_branching_statement.md
# compares glean with: golden numbers, finite differences, resume, and a model glean reads.
add_test(NAME pvrnn_statement_python
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/pvrnn_statement_test.py
    --statement ${PROJECT_SOURCE_DIR}/scripts/pvrnn_statement.py
    --glean $<TARGET_FILE:glean>
    --template ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
    --train_data ${PROJECT_SOURCE_DIR}/data/branching_path/train/path_2g_60_softmax10.npy
    --test_dir ${PROJECT_SOURCE_DIR}/data/branching_path/test)
set_tests_properties(pvrnn_statement_python PROPERTIES TIMEOUT 300)

# docker/: compose and Prometheus configs validated by docker-compose and promtool.
add_test(NAME docker_config COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker_config_test.sh)

# glean-sim serve on loopback, through the client library.
if(GLEAN_BUILD_SIM)
  add_executable(sim_service_test sim_service_test.cc)
  target_link_libraries(sim_service_test PRIVATE glean::client glean::grpc_services glean::models
                        glean::base glean::warnings GTest::gtest_main)
  target_compile_definitions(sim_service_test PRIVATE
    GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(sim_service_test glean-sim)
  gtest_discover_tests(sim_service_test PROPERTIES TIMEOUT 300)

  add_executable(arm_experiment_test arm_experiment_test.cc)
  target_link_libraries(arm_experiment_test PRIVATE glean::base glean::proto glean::warnings
                        GTest::gmock GTest::gtest_main)
  target_compile_definitions(arm_experiment_test PRIVATE
    GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(arm_experiment_test glean glean-server glean-sim)
  gtest_discover_tests(arm_experiment_test PROPERTIES TIMEOUT 600)

  add_test(NAME simulator_api_python
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/simulator_api_test.py
      --sim $<TARGET_FILE:glean-sim>
      --proto_dir ${PROJECT_SOURCE_DIR}/proto
      --data ${PROJECT_SOURCE_DIR}/data/arm)
  set_tests_properties(simulator_api_python PROPERTIES TIMEOUT 300)
endif()
