# Integration tests: they run the real binaries from build/bin.
glean_test(cli_test SOURCES cli_test.cc LIBS glean::model_io glean::base DEPENDS glean)
glean_test(sweep_cli_test SOURCES sweep_cli_test.cc LIBS glean::model_io glean::base glean::proto absl::strings
           DEPENDS glean glean-sim)

# tests/testing/temp_dir.h: the directories tests make go when the process that made them exits.
glean_test(temp_dir_test SOURCES temp_dir_test.cc LIBS glean::base)

# GLean planning with the shipped 2D models.
glean_test(planner_test SOURCES planner_test.cc LIBS glean::model_io)
glean_test(look_ahead_test SOURCES look_ahead_test.cc LIBS glean::model_io)
glean_test(online_planner_test SOURCES online_planner_test.cc LIBS glean::model_io)

# glean-server on loopback, through the generated stubs and the client library, one concern a
# target, all on the ServerTest fixture (tests/testing/server_fixture.h): plans and the models
# served; what becomes of bad, hostile and oversized requests; limits and cancellation; drain,
# reload and the client's retries across them.
set(server_test_libs glean::client glean::grpc_services glean::model_io glean::base)
glean_test(server_plan_test SOURCES server_plan_test.cc LIBS ${server_test_libs}
  DEPENDS glean-server glean)
glean_test(server_requests_test SOURCES server_requests_test.cc LIBS ${server_test_libs}
  DEPENDS glean-server)
glean_test(server_limits_test SOURCES server_limits_test.cc LIBS ${server_test_libs}
  DEPENDS glean-server glean)
glean_test(server_lifecycle_test SOURCES server_lifecycle_test.cc LIBS ${server_test_libs}
  DEPENDS glean-server)

# TLS, mutual TLS and tokens on glean-server and glean-sim, with certificates made by
# scripts/make_test_certs.sh.
glean_test(security_test
  SOURCES security_test.cc
  LIBS glean::client glean::grpc_services glean::base absl::strings absl::synchronization
  DEPENDS glean-server glean-sim)

# Online planning sessions (Planner.Control) on glean-server over loopback; the helper client is
# a process the tests kill.
if(GLEAN_BUILD_TESTS)
  add_executable(control_test_client testing/control_client_main.cc)
  target_link_libraries(control_test_client PRIVATE glean::client absl::strings glean::warnings)
endif()
glean_test(control_test
  SOURCES control_test.cc
  LIBS glean::client glean::grpc_services glean::model_io glean::models glean::base
  DEPENDS glean-server control_test_client
  TIMEOUT 300)

# The same API from outside: a Python grpcio client, health, reflection, and the metrics through
# prometheus_client's parser and promtool.
add_test(NAME planner_api_python
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/planner_api_test.py
    --server $<TARGET_FILE:glean-server>
    --model ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
    --proto_dir ${PROJECT_SOURCE_DIR}/proto
    --version ${PROJECT_VERSION})
set_tests_properties(planner_api_python PROPERTIES TIMEOUT 300)

# The same guards from grpcio: TLS credentials, a bearer token in metadata, health and reflection
# open.
add_test(NAME security_api_python
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/security_api_test.py
    --server $<TARGET_FILE:glean-server>
    --model ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
    --proto_dir ${PROJECT_SOURCE_DIR}/proto
    --make_certs ${PROJECT_SOURCE_DIR}/scripts/make_test_certs.sh)
set_tests_properties(security_api_python PROPERTIES TIMEOUT 300)

# The independent numpy statement of the reference PV-RNN that docs/experiments/branching_statement.md
# compares glean with: golden numbers, finite differences, resume, and a model glean reads.
add_test(NAME pvrnn_statement_python
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/pvrnn_statement_test.py
    --statement ${PROJECT_SOURCE_DIR}/scripts/pvrnn_statement.py
    --glean $<TARGET_FILE:glean>
    --template ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
    --train_data ${PROJECT_SOURCE_DIR}/data/branching_path/train/path_2g_60_softmax10.npy
    --test_dir ${PROJECT_SOURCE_DIR}/data/branching_path/test)
set_tests_properties(pvrnn_statement_python PROPERTIES TIMEOUT 300)

# scripts/concat_datasets.py, which makes data/arm_refwide from two generated datasets.
add_test(NAME concat_datasets_python
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/concat_datasets_test.py
    --script ${PROJECT_SOURCE_DIR}/scripts/concat_datasets.py)

# scripts/tidy_sources.py, which finds the translation units clang-tidy checks (scripts/tidy.sh).
add_test(NAME tidy_sources_python
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/tidy_sources_test.py
    --script ${PROJECT_SOURCE_DIR}/scripts/tidy_sources.py)

# scripts/bench_side_by_side.py, which compares two glean-bench builds, with the real glean-bench.
if(GLEAN_BUILD_BENCHMARKS)
  add_test(NAME bench_side_by_side_python
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/bench_side_by_side_test.py
      --script ${PROJECT_SOURCE_DIR}/scripts/bench_side_by_side.py
      --bench $<TARGET_FILE:glean-bench>)
endif()

# docker/: compose and Prometheus configs validated by docker-compose and promtool, the images'
# rules, and (with the simulator built, as the image builds it) the runtime packages against the
# libraries the binaries load.
if(GLEAN_BUILD_SIM)
  add_test(NAME docker_config COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker_config_test.sh
    $<TARGET_FILE_DIR:glean-server>)
else()
  add_test(NAME docker_config COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker_config_test.sh)
endif()

# The include rules of docs/architecture.md, and the checker itself on trees that break them.
add_test(NAME include_rules COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/include_rules_test.sh)

# Every relative link in README.md and docs/ points at a file and anchor that exist.
add_test(NAME doc_links COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_links.sh)

# scripts/slurm_cluster.sh: a real single-node Slurm cluster in a temporary directory runs job
# arrays, reports failed tasks and leaves nothing running. Needs root and scripts/setup.sh's
# slurm-wlm and munge; `ctest -L slurm` selects it.
add_test(NAME slurm_cluster COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_test.sh)
set_tests_properties(slurm_cluster PROPERTIES TIMEOUT 300 LABELS slurm RESOURCE_LOCK slurm_cluster)
# `glean sweep --backend slurm` on such a cluster, against the local backend's report.
glean_test(sweep_slurm_test SOURCES sweep_slurm_test.cc LIBS glean::model_io glean::base absl::strings
           DEPENDS glean LABELS slurm RESOURCE_LOCK slurm_cluster)

# glean-sim serve on loopback, through the client library.
if(GLEAN_BUILD_SIM)
  # The binaries' command lines: --help, --version, refused flags.
  glean_test(cli_flags_test SOURCES cli_flags_test.cc LIBS glean::base
    DEPENDS glean glean-server glean-sim)
  target_compile_definitions(cli_flags_test PRIVATE GLEAN_VERSION="${PROJECT_VERSION}"
                             GLEAN_REVISION="${GLEAN_REVISION}")
  if(GLEAN_BUILD_BENCHMARKS)
    # bench/ comes after tests/; CMake resolves the dependencies once every target is known.
    add_dependencies(cli_flags_test glean-bench glean-load-bench glean-sim-step-bench)
    target_compile_definitions(cli_flags_test PRIVATE GLEAN_BENCHMARKS)
  endif()

  # The CLI against real daemons on loopback: health checks, the same refusals local and served.
  glean_test(cli_daemon_test SOURCES cli_daemon_test.cc LIBS glean::base absl::strings
    DEPENDS glean glean-server glean-sim)

  glean_test(plan_options_paths_test SOURCES plan_options_paths_test.cc
    LIBS glean::cli glean::server glean::client glean::grpc_services glean::models)

  glean_test(sim_service_test
    SOURCES sim_service_test.cc
    LIBS glean::client glean::grpc_services glean::models glean::base
    DEPENDS glean-sim)
  glean_test(sim_episode_test
    SOURCES sim_episode_test.cc
    LIBS glean::client glean::sim_tool glean::base
    DEPENDS glean-sim
    TIMEOUT 120)
  glean_test(arm_experiment_test
    SOURCES arm_experiment_test.cc
    LIBS glean::experiments glean::sim_tool glean::base glean::proto GTest::gmock
    DEPENDS glean glean-server glean-sim
    TIMEOUT 600)

  add_test(NAME simulator_api_python
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/simulator_api_test.py
      --sim $<TARGET_FILE:glean-sim>
      --proto_dir ${PROJECT_SOURCE_DIR}/proto
      --data ${PROJECT_SOURCE_DIR}/data/arm)
  set_tests_properties(simulator_api_python PROPERTIES TIMEOUT 300)
endif()

# python/: the glean_client package, generated, pip-installed offline and used against the real
# glean-server and glean-sim.
if(GLEAN_BUILD_SIM)
  add_test(NAME python_client
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/python/tests/client_test.py
      --server $<TARGET_FILE:glean-server>
      --sim $<TARGET_FILE:glean-sim>
      --model ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
      --proto_dir ${PROJECT_SOURCE_DIR}/proto
      --data ${PROJECT_SOURCE_DIR}/data/arm)
  set_tests_properties(python_client PROPERTIES TIMEOUT 300)

  # docker/Dockerfile's HEALTHCHECK commands, run against the real daemons.
  add_test(NAME docker_healthcheck
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/healthcheck_test.py
      --bin_dir $<TARGET_FILE_DIR:glean-server>
      --dockerfile ${PROJECT_SOURCE_DIR}/docker/Dockerfile
      --model_repository ${PROJECT_SOURCE_DIR}/model_repository)
  set_tests_properties(docker_healthcheck PROPERTIES TIMEOUT 120)

  # glean_client over TLS with a bearer token against glean-server's --tls_cert and
  # --auth_token_file.
  add_test(NAME python_client_tls
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/python/tests/tls_client_test.py
      --server $<TARGET_FILE:glean-server>
      --sim $<TARGET_FILE:glean-sim>
      --model ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
      --proto_dir ${PROJECT_SOURCE_DIR}/proto
      --data ${PROJECT_SOURCE_DIR}/data/arm)
  set_tests_properties(python_client_tls PROPERTIES TIMEOUT 300)

  # docker/grafana's dashboard: every metric its panels read is exported by the real daemons
  # after a plan and an episode, and every expression parses in promtool.
  add_test(NAME grafana_dashboard
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/dashboard_test.py
      --server $<TARGET_FILE:glean-server>
      --sim $<TARGET_FILE:glean-sim>
      --model ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
      --data ${PROJECT_SOURCE_DIR}/data/arm
      --dashboard ${PROJECT_SOURCE_DIR}/docker/grafana/glean-dashboard.json)
  set_tests_properties(grafana_dashboard PROPERTIES TIMEOUT 300)
endif()

# deploy/k8s: rendered by kubectl kustomize, checked against the Kubernetes API types and the
# operating rules, and refused when a rule is broken.
add_test(NAME k8s_manifests
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/k8s_manifests_test.py
    --root ${PROJECT_SOURCE_DIR})
