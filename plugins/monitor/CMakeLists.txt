# The page is compiled in (served from memory): page.html becomes a string
# literal, regenerated when the file changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/page.html")
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/page.html" MONITOR_PAGE_HTML)
configure_file(page_html.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/page_html.cpp" @ONLY)

find_package(Threads REQUIRED)
driftflow_add_core(monitor_core
  SOURCES octave_allan.cpp stream_counts.cpp stream_analysis.cpp http_server.cpp listen_address.cpp
          monitor_hub.cpp request_routing.cpp
          "${CMAKE_CURRENT_BINARY_DIR}/page_html.cpp"
  LIBS driftflow::driftflow Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
driftflow_add_plugin(monitor SOURCES plugin.cpp LIBS monitor_core)
