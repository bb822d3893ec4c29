# End-to-end tests of network streams: two driftflow processes (or one and
# a hand-made ZeroMQ peer) on 127.0.0.1 with ephemeral ports.
driftflow_add_test(test_network SOURCES network_e2e_test.cpp network_peer_test.cpp
  network_fan_test.cpp network_float32_test.cpp link_helpers.cpp environment_expansion_test.cpp
  key_files_test.cpp network_session_test.cpp network_unit_test.cpp repeat_limiter_test.cpp
  LIBS driftflow::host nlohmann_json::nlohmann_json)
add_dependencies(test_network driftflow_cli file_source csv_sink null_sink)
if(TARGET allan_sink)
  add_dependencies(test_network allan_sink)
endif()

# The link cut and restored by a TCP proxy the test controls, and two hosts
# made of network namespaces (root only; skipped otherwise).
driftflow_add_test(test_network_links
  SOURCES network_link_cut_test.cpp network_netns_test.cpp tcp_proxy.cpp link_helpers.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_network_links driftflow_cli file_source csv_sink)
