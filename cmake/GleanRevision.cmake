# GLEAN_REVISION: the git revision the build was configured from (`git rev-parse --short HEAD`,
# with "-dirty" when tracked files differ from it), or "unknown" outside a git checkout, as in a
# build from a source tarball. Captured at configure time: `--version` names the configured tree.
set(GLEAN_REVISION unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(
    COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    OUTPUT_VARIABLE glean_head
    RESULT_VARIABLE glean_head_result
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(glean_head_result EQUAL 0 AND glean_head)
    set(GLEAN_REVISION ${glean_head})
    execute_process(
      COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      OUTPUT_VARIABLE glean_changes
      ERROR_QUIET)
    if(glean_changes)
      string(APPEND GLEAN_REVISION "-dirty")
    endif()
  endif()
endif()
message(STATUS "glean ${PROJECT_VERSION}, git ${GLEAN_REVISION}")
