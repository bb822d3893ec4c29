driftflow_add_core(model_identifier_core
  SOURCES mackinnon.cpp adf.cpp correlogram.cpp arma_transform.cpp arma_likelihood.cpp
          quasi_newton.cpp arma_fit.cpp ar_noise_model.cpp identify.cpp
  LIBS Eigen3::Eigen Threads::Threads)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/plugin.cpp")
  driftflow_add_plugin(model_identifier
    SOURCES plugin.cpp identify_json.cpp
    LIBS model_identifier_core nlohmann_json::nlohmann_json)
endif()
