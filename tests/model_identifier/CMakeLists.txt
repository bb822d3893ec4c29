driftflow_add_test(test_model_identifier
  SOURCES reference_test.cpp bad_input_test.cpp kernels_test.cpp cli_identify_test.cpp
    best_known_test.cpp slow_convergence_likelihood_test.cpp noise_split_test.cpp
    batched_likelihood_test.cpp task_graph_test.cpp gradient_test.cpp perturbed_starts_test.cpp
    initial_state_test.cpp
    search_take_test.cpp choose_best_test.cpp
  LIBS model_identifier_core nlohmann_json::nlohmann_json)
# The node's checkpoint state (identifier_state.cpp), where the plugin is built.
if(TARGET model_identifier_state)
  driftflow_add_test(test_model_identifier_state SOURCES identifier_state_test.cpp
    LIBS model_identifier_state)
endif()
