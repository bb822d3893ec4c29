driftflow_add_test(test_monitor
  SOURCES octave_allan_test.cpp stream_figures_test.cpp listen_address_test.cpp
          http_server_test.cpp monitor_hub_test.cpp monitor_cli_test.cpp
  LIBS monitor_core)

# The page in headless Chromium against a live capture on the serial
# emulator (browser_test.py says what it checks).
add_test(NAME Monitor.browser
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py
          --build ${CMAKE_BINARY_DIR} --source ${CMAKE_SOURCE_DIR})
set_tests_properties(Monitor.browser PROPERTIES TIMEOUT 300
  SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
