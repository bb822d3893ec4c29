find_package(GTest REQUIRED)
include(GoogleTest)

# Real recordings live outside the repository (no licence to redistribute);
# tests that use them skip themselves where the folder is absent.
get_filename_component(DRIFTFLOW_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

# Paths every test and the support library are compiled with.
set(DRIFTFLOW_TEST_DEFINITIONS
  DRIFTFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  DRIFTFLOW_BINARY_DIR="${CMAKE_BINARY_DIR}"
  DRIFTFLOW_PLUGIN_DIR="${DRIFTFLOW_BUILD_PLUGIN_DIR}"
  DRIFTFLOW_CLI="$<TARGET_FILE:driftflow_cli>"
  DRIFTFLOW_SHARED_DATA_DIR="${DRIFTFLOW_SHARED_DATA_DIR}"
  DRIFTFLOW_FIXTURE_DIR="${CMAKE_SOURCE_DIR}/tests/fixtures"
  TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/support/test_plugins"
  BAD_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/support/bad_plugins")

# Every test links the support library, so it comes first and is not
# subject to DRIFTFLOW_ONLY.
add_subdirectory(support)

# driftflow_add_test(NAME SOURCES src... [LIBS libs...])
function(driftflow_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main driftflow_test_support
    ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE ${DRIFTFLOW_TEST_DEFINITIONS})
  driftflow_warnings(${name})
  # Generous: the exact-likelihood grids run for minutes under ASan at -O0.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900
    # GTEST_SKIP: counted as skipped (not passed) by ctest, and listed with
    # the reason by scripts/ctest_skipped.sh.
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

driftflow_add_subdirs("${CMAKE_CURRENT_SOURCE_DIR}" EXCEPT support)  # support: added above
