# Fuzz targets, one per parser of outside input (fuzz/README.md). Each <name>_fuzzer.cc defines
# LLVMFuzzerTestOneInput. With GLEAN_FUZZ (clang) the binary glean-fuzz-<name> is a libFuzzer
# fuzzer; otherwise it links replay_main.cc. Either way CTest runs it once over its seeds and its
# regression inputs (fuzz/regressions/<name>/), so a crash found once stays fixed in every build.

set(GLEAN_FUZZ_SEED_ROOT ${CMAKE_BINARY_DIR}/fuzz/seeds)

# glean_fuzz_target(<name> LIBS <deps...> [SEEDS <files...>] [PROTO <file under proto/>])
# Its seed corpus, assembled in ${GLEAN_FUZZ_SEED_ROOT}/<name>: the SEEDS (shipped files, named
# by their path) and the files in fuzz/seeds/<name>/. With PROTO, a .textproto there is encoded
# in binary as the message its first line names ("# proto-message: glean.v1.PlanRequest").
function(glean_fuzz_target name)
  cmake_parse_arguments(ARG "" "PROTO" "LIBS;SEEDS" ${ARGN})
  set(target glean-fuzz-${name})
  set(seed_dir ${GLEAN_FUZZ_SEED_ROOT}/${name})
  set(seeds)
  foreach(file ${ARG_SEEDS})
    file(RELATIVE_PATH relative ${PROJECT_SOURCE_DIR} ${file})
    string(REPLACE "/" "_" flat ${relative})
    add_custom_command(OUTPUT ${seed_dir}/${flat}
      COMMAND ${CMAKE_COMMAND} -E copy ${file} ${seed_dir}/${flat}
      DEPENDS ${file} VERBATIM)
    list(APPEND seeds ${seed_dir}/${flat})
  endforeach()
  file(GLOB own_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}/*)
  foreach(file ${own_seeds})
    get_filename_component(file_name ${file} NAME)
    if(ARG_PROTO AND file_name MATCHES "\\.textproto$")
      file(STRINGS ${file} header LIMIT_COUNT 1 REGEX "^# proto-message: ")
      string(REPLACE "# proto-message: " "" message "${header}")
      if(NOT message)
        message(FATAL_ERROR "${file}: the first line must be '# proto-message: <message>'")
      endif()
      set(out ${seed_dir}/${file_name}.pb)
      add_custom_command(OUTPUT ${out}
        COMMAND sh -c "\"$0\" --encode=$1 -I \"$2\" \"$3\" < \"$4\" > \"$5\""
                $<TARGET_FILE:protobuf::protoc> ${message} ${PROJECT_SOURCE_DIR}/proto
                ${PROJECT_SOURCE_DIR}/proto/${ARG_PROTO} ${file} ${out}
        DEPENDS ${file} ${PROJECT_SOURCE_DIR}/proto/${ARG_PROTO} VERBATIM)
    else()
      set(out ${seed_dir}/${file_name})
      add_custom_command(OUTPUT ${out} COMMAND ${CMAKE_COMMAND} -E copy ${file} ${out}
                         DEPENDS ${file} VERBATIM)
    endif()
    list(APPEND seeds ${out})
  endforeach()
  add_custom_target(${target}-seeds DEPENDS ${seeds})

  add_executable(${target} ${name}_fuzzer.cc)
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} glean::warnings)
  glean_expose_headers(${target} PRIVATE)
  target_compile_definitions(${target} PRIVATE GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(GLEAN_FUZZ)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${target} PRIVATE replay_main.cc)
    # Alone: beside a target's definition of LLVMFuzzerInitialize, its test of the weak
    # declaration would be a comparison the compiler refuses.
    set_source_files_properties(replay_main.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
  add_dependencies(${target} ${target}-seeds)
  add_dependencies(glean-fuzzers ${target})

  if(GLEAN_BUILD_TESTS OR GLEAN_FUZZ)
    set(inputs ${seed_dir})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_${name}_replay COMMAND ${target} -runs=0 ${inputs})
    set_tests_properties(fuzz_${name}_replay PROPERTIES TIMEOUT 300)
  endif()
endfunction()

add_custom_target(glean-fuzzers)

file(GLOB config_seeds ${PROJECT_SOURCE_DIR}/models/configs/*.textproto)
set(path_data ${PROJECT_SOURCE_DIR}/data/branching_path/test)

glean_fuzz_target(model_file
  LIBS glean::model_io
  SEEDS ${PROJECT_SOURCE_DIR}/model_repository/branching_strong/1/model.pb
        ${PROJECT_SOURCE_DIR}/model_repository/arm_fm/1/model.pb
        ${PROJECT_SOURCE_DIR}/model_repository/arm_si/1/model.pb)
glean_fuzz_target(train_config LIBS glean::model_io SEEDS ${config_seeds})
glean_fuzz_target(npy
  LIBS glean::model_io glean::models
  SEEDS ${path_data}/path_2g_test_0_softmax10.npy ${path_data}/path_2g_test_1_softmax10.npy)
glean_fuzz_target(csv
  LIBS glean::model_io glean::models
  SEEDS ${path_data}/path_2g_test_0_softmax10.csv ${path_data}/path_2g_test_1_softmax10.csv
        ${PROJECT_SOURCE_DIR}/data/arm/test_scenes.csv)
glean_fuzz_target(plan_request LIBS glean::server glean::model_io PROTO glean/v1/planner.proto)
if(GLEAN_BUILD_SIM)
  glean_fuzz_target(execute_plan_request
    LIBS glean::sim_service glean::sim PROTO glean/v1/simulator.proto)
endif()
