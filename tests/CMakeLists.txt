find_package(GTest REQUIRED)
include(GoogleTest)

# Real recordings live outside the repository (no licence to redistribute);
# tests that use them skip themselves where the folder is absent.
get_filename_component(DRIFTFLOW_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

# driftflow_add_test(NAME SOURCES src... [LIBS libs...])
function(driftflow_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    DRIFTFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    DRIFTFLOW_BINARY_DIR="${CMAKE_BINARY_DIR}"
    DRIFTFLOW_PLUGIN_DIR="${DRIFTFLOW_BUILD_PLUGIN_DIR}"
    DRIFTFLOW_CLI="$<TARGET_FILE:driftflow_cli>"
    DRIFTFLOW_SHARED_DATA_DIR="${DRIFTFLOW_SHARED_DATA_DIR}"
    DRIFTFLOW_FIXTURE_DIR="${CMAKE_SOURCE_DIR}/tests/fixtures")
  driftflow_warnings(${name})
  # Generous: the exact-likelihood grids run for minutes under ASan at -O0.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)
endfunction()

driftflow_add_subdirs("${CMAKE_CURRENT_SOURCE_DIR}")
