driftflow_add_core(model_identifier_core
  SOURCES mackinnon.cpp adf.cpp correlogram.cpp arma_transform.cpp arma_filter.cpp arma_filter_avx2.cpp arma_augmented_avx2.cpp arma_initial_state.cpp arma_tangent_filter.cpp arma_likelihood.cpp
          quasi_newton.cpp arma_fit.cpp arma_grid.cpp perturbed_starts.cpp ar_noise_model.cpp identify.cpp
  LIBS Eigen3::Eigen Threads::Threads)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/plugin.cpp")
  # What the node holds between messages and its checkpoint form: a library
  # of its own (batches, so the framework, unlike the core), which
  # tests/model_identifier round-trips without a Context.
  add_library(model_identifier_state STATIC identifier_state.cpp)
  target_include_directories(model_identifier_state PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(model_identifier_state
    PUBLIC driftflow::driftflow nlohmann_json::nlohmann_json)
  # Linked into the plugin, whose symbols stay hidden.
  set_target_properties(model_identifier_state PROPERTIES
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  driftflow_warnings(model_identifier_state)
  driftflow_add_plugin(model_identifier
    SOURCES plugin.cpp identify_json.cpp
    LIBS model_identifier_core model_identifier_state nlohmann_json::nlohmann_json)
endif()
