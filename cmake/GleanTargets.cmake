# Helpers that give every glean target the same shape: one library per folder under the name
# glean_<name> with the alias glean::<name>, warnings as errors on our own code only, and tests
# discovered by CTest with the paths they read baked in.

# glean_library(<name> SOURCES <files...> [PUBLIC <deps...>] [PRIVATE <deps...>]
#               [OPTIMIZE <flag>] [DEFINES <defs...>])
# A static library glean_<name> (alias glean::<name>) whose headers are included from the
# source root ("models/plan.h"). An INTERFACE library when there are no SOURCES.
function(glean_library name)
  cmake_parse_arguments(ARG "" "OPTIMIZE" "SOURCES;PUBLIC;PRIVATE;DEFINES" ${ARGN})
  set(target glean_${name})
  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} glean::warnings)
    # A sanitizer build keeps its own level: instrumented -O3 code takes minutes to compile.
    if(ARG_OPTIMIZE AND NOT GLEAN_SANITIZE)
      target_compile_options(${target} PRIVATE ${ARG_OPTIMIZE})
    endif()
    if(ARG_DEFINES)
      target_compile_definitions(${target} PRIVATE ${ARG_DEFINES})
    endif()
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
  endif()
  add_library(glean::${name} ALIAS ${target})
endfunction()

# glean_test(<name> SOURCES <files...> LIBS <deps...> [DEPENDS <targets...>] [TIMEOUT <s>]
#            [LABELS <labels...>] [RESOURCE_LOCK <name>])
# A GoogleTest executable linked with gtest_main, compiled with GLEAN_SOURCE_DIR and
# GLEAN_BIN_DIR (where the project's binaries are built), each test case a CTest test. DEPENDS
# names the binaries it runs, so that they are built first.
function(glean_test name)
  if(NOT GLEAN_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT;RESOURCE_LOCK" "SOURCES;LIBS;DEPENDS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} glean::warnings GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  if(ARG_DEPENDS)
    add_dependencies(${name} ${ARG_DEPENDS})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(properties TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  if(ARG_RESOURCE_LOCK)
    list(APPEND properties RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  gtest_discover_tests(${name} PROPERTIES ${properties} DISCOVERY_TIMEOUT 60)
endfunction()

# glean_executable(<name> SOURCES <files...> LIBS <deps...>): a binary of the project, with
# GLEAN_VERSION defined.
function(glean_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} glean::warnings)
  target_compile_definitions(${name} PRIVATE GLEAN_VERSION="${PROJECT_VERSION}")
endfunction()
