# Run at every build (cmake -P): writes OUT, a header defining
# DRIFTFLOW_SOURCE_REVISION as `git describe` of SOURCE_DIR gives it now
# ("unknown" outside a checkout), and rewrites it only when the revision
# changed, so a build records the revision it was built from and
# recompiles only the file that includes it when that changes.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE revision
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE result)
if(NOT result EQUAL 0 OR revision STREQUAL "")
  set(revision "unknown")
endif()
set(text "// Written at build time by cmake/SourceRevision.cmake.\n#define DRIFTFLOW_SOURCE_REVISION \"${revision}\"\n")
set(old "")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
