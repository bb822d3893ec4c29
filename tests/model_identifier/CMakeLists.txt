driftflow_add_test(test_model_identifier
  SOURCES reference_test.cpp bad_input_test.cpp kernels_test.cpp cli_identify_test.cpp
    best_known_test.cpp slow_convergence_likelihood_test.cpp noise_split_test.cpp
  LIBS model_identifier_core nlohmann_json::nlohmann_json)
