# Helpers that give every glean target the same shape: one library per folder under the name
# glean_<name> with the alias glean::<name>, warnings as errors on our own code only, and tests
# discovered by CTest with the paths they read baked in.
#
# Headers are included from the source root ("models/plan.h"), but no target has the whole root
# on its include path: each library exposes its own folder's headers through a directory of its
# own under <build>/include/, so a target sees the headers of what it links and no others, and
# an include of a library it does not link fails to build.

# glean_expose_headers(<target> <PUBLIC|PRIVATE|INTERFACE> [HEADERS <files...> | NONE]
#                      [SUBDIRS <dirs...>] [ROOT <name>])
# Puts <build>/include/<ROOT, default target>/ on <target>'s include path, holding links to the
# headers of the current folder (HEADERS: only these; SUBDIRS: those folders' headers too) at
# their paths from the source root.
function(glean_expose_headers target visibility)
  cmake_parse_arguments(ARG "" "ROOT" "HEADERS;SUBDIRS" ${ARGN})
  if(NOT ARG_ROOT)
    set(ARG_ROOT ${target})
  endif()
  set(root ${PROJECT_BINARY_DIR}/include/${ARG_ROOT})
  if(ARG_HEADERS STREQUAL "NONE")
    set(headers "")
  elseif(ARG_HEADERS)
    list(TRANSFORM ARG_HEADERS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE headers)
  else()
    file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  endif()
  foreach(dir ${ARG_SUBDIRS})
    file(GLOB more CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.h)
    list(APPEND headers ${more})
  endforeach()
  # Made anew at every configure, so that a header removed from the folder is gone here too.
  file(REMOVE_RECURSE ${root})
  foreach(header ${headers})
    file(RELATIVE_PATH path ${PROJECT_SOURCE_DIR} ${header})
    get_filename_component(dir ${root}/${path} DIRECTORY)
    file(MAKE_DIRECTORY ${dir})
    file(CREATE_LINK ${header} ${root}/${path} SYMBOLIC)
  endforeach()
  target_include_directories(${target} ${visibility} ${root})
endfunction()

# glean_library(<name> SOURCES <files...> [PUBLIC <deps...>] [PRIVATE <deps...>]
#               [OPTIMIZE <flag>] [DEFINES <defs...>] [HEADERS <files...>] [SUBDIRS <dirs...>]
#               [PRIVATE_SUBDIRS <dirs...>])
# A static library glean_<name> (alias glean::<name>) exposing its folder's headers (or HEADERS,
# and SUBDIRS' too; glean_expose_headers), and PRIVATE_SUBDIRS' headers to its own sources only.
# An INTERFACE library when there are no SOURCES.
function(glean_library name)
  cmake_parse_arguments(ARG "" "OPTIMIZE"
                        "SOURCES;PUBLIC;PRIVATE;DEFINES;HEADERS;SUBDIRS;PRIVATE_SUBDIRS" ${ARGN})
  set(target glean_${name})
  set(expose HEADERS ${ARG_HEADERS} SUBDIRS ${ARG_SUBDIRS})
  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    glean_expose_headers(${target} PUBLIC ${expose})
    if(ARG_PRIVATE_SUBDIRS)
      glean_expose_headers(${target} PRIVATE HEADERS NONE SUBDIRS ${ARG_PRIVATE_SUBDIRS}
                           ROOT ${target}_private)
    endif()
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
    glean_expose_headers(${target} INTERFACE ${expose})
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
  endif()
  add_library(glean::${name} ALIAS ${target})
endfunction()

# The definitions every test is compiled with (and the precompiled headers they share), which
# also link glean::native: a precompiled header serves only translation units compiled with the
# same -march and -pthread (gRPC's targets bring -pthread, in re2's pkg-config flags).
function(glean_test_definitions name)
  target_compile_definitions(${name} PRIVATE
    GLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLEAN_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  target_compile_options(${name} PRIVATE -pthread)
endfunction()

# glean_test(<name> SOURCES <files...> LIBS <deps...> [DEPENDS <targets...>] [TIMEOUT <s>]
#            [LABELS <labels...>] [RESOURCE_LOCK <name>] [SUBDIRS <dirs...>])
# A GoogleTest executable linked with gtest_main and the test helpers (glean::test_support,
# tests/testing/), seeing its own folder's headers, compiled with GLEAN_SOURCE_DIR and
# GLEAN_BIN_DIR (where the project's binaries are built), each test case a CTest test. DEPENDS
# names the binaries it runs, so that they are built first. With GLEAN_TEST_PCH it reuses the
# precompiled headers of tests/testing/precompiled_headers.h.
function(glean_test name)
  if(NOT GLEAN_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT;RESOURCE_LOCK" "SOURCES;LIBS;DEPENDS;LABELS;SUBDIRS"
                        ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} glean::test_support glean::warnings
                        glean::native GTest::gtest_main)
  glean_expose_headers(${name} PRIVATE SUBDIRS ${ARG_SUBDIRS})
  glean_test_definitions(${name})
  if(GLEAN_TEST_PCH)
    target_precompile_headers(${name} REUSE_FROM glean_test_pch)
  endif()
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

# glean_executable(<name> SOURCES <files...> LIBS <deps...> [SUBDIRS <dirs...>]): a binary of
# the project, seeing its own folder's headers (and SUBDIRS'), with GLEAN_VERSION defined.
function(glean_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;SUBDIRS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} glean::warnings)
  glean_expose_headers(${name} PRIVATE SUBDIRS ${ARG_SUBDIRS})
  target_compile_definitions(${name} PRIVATE GLEAN_VERSION="${PROJECT_VERSION}")
endfunction()
