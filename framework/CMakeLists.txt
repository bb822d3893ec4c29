# The protobuf messages (proto/) are generated once, into libdriftflow.
set(proto_files
  ${CMAKE_CURRENT_SOURCE_DIR}/proto/driftflow/messages.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/proto/driftflow/graph.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/proto/driftflow/wire.proto)
set(proto_out ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${proto_out}/driftflow)
set(proto_srcs)
set(proto_hdrs)
foreach(proto IN LISTS proto_files)
  get_filename_component(stem ${proto} NAME_WE)
  list(APPEND proto_srcs ${proto_out}/driftflow/${stem}.pb.cc)
  list(APPEND proto_hdrs ${proto_out}/driftflow/${stem}.pb.h)
  add_custom_command(
    OUTPUT ${proto_out}/driftflow/${stem}.pb.cc ${proto_out}/driftflow/${stem}.pb.h
    COMMAND protobuf::protoc --cpp_out=${proto_out} -I ${CMAKE_CURRENT_SOURCE_DIR}/proto ${proto}
    DEPENDS ${proto} protobuf::protoc
    COMMENT "protoc ${stem}.proto")
endforeach()

# libdriftflow: what the public headers promise (src/api) and the
# generated messages. The only shared library the plugins link, so the host
# and every plugin share one copy of each protobuf descriptor.
file(GLOB api_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/api/*.cpp)
add_library(driftflow SHARED ${api_srcs} ${proto_srcs})
add_library(driftflow::driftflow ALIAS driftflow)
set_target_properties(driftflow PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(driftflow
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${proto_out}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(driftflow
  # Threads: the plugin API starts threads (driftflow/run_thread.hpp).
  PUBLIC protobuf::libprotobuf Boost::headers Threads::Threads
  PRIVATE Boost::filesystem ${CMAKE_DL_LIBS})
# Warnings as errors on our sources only; generated code is protoc's.
set_source_files_properties(${api_srcs} PROPERTIES COMPILE_OPTIONS "${DRIFTFLOW_WARNING_FLAGS}")

# The host side, one static library per folder of src/, each linking only
# the layers below it (src/<folder>/README.md says what each owns):
#   runtime  <-  net  <-  graph (binding resolution only)  <-  engine  <-  cli
#   runtime  <-  results (publishing a run's folder)  <-  session  <-  cli
#   results (SHA-256)  <-  checkpoint (the committed checkpoint file)  <-  engine
#   engine  <-  session (a run as a whole: provenance, publishing)  <-  cli, python
#   host (registry)  <-  graph
# Plugins never see any of it.
function(driftflow_host_layer name folder)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
  target_link_libraries(${name} PUBLIC ${ARGN})
  driftflow_warnings(${name})
endfunction()
driftflow_host_layer(driftflow_runtime runtime driftflow PkgConfig::ZMQ Threads::Threads)
driftflow_host_layer(driftflow_net net driftflow_runtime nlohmann_json::nlohmann_json)
driftflow_host_layer(driftflow_registry host driftflow Boost::filesystem ${CMAKE_DL_LIBS})
driftflow_host_layer(driftflow_graph graph driftflow_registry driftflow_net)
driftflow_host_layer(driftflow_results results driftflow_runtime nlohmann_json::nlohmann_json
  OpenSSL::Crypto)
driftflow_host_layer(driftflow_checkpoint checkpoint driftflow_results)
driftflow_host_layer(driftflow_engine engine driftflow_graph driftflow_net driftflow_runtime
  driftflow_checkpoint)
driftflow_host_layer(driftflow_session session driftflow_engine driftflow_results
  nlohmann_json::nlohmann_json)
# Everything the CLI, the Python module, the tests and the benchmarks use of
# the host side.
add_library(driftflow_host INTERFACE)
add_library(driftflow::host ALIAS driftflow_host)
target_link_libraries(driftflow_host INTERFACE driftflow_session driftflow_engine driftflow_results)

# The command-line tool: one file per verb under src/cli.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(driftflow_cli ${cli_srcs})
set_target_properties(driftflow_cli PROPERTIES OUTPUT_NAME driftflow
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}"
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(driftflow_cli PRIVATE driftflow_host Boost::program_options Boost::filesystem
  nlohmann_json::nlohmann_json)
driftflow_warnings(driftflow_cli)
target_compile_definitions(driftflow_cli PRIVATE DRIFTFLOW_VERSION_TEXT="${PROJECT_VERSION}")
# What run.json says this driftflow is: the source revision at build time
# (a header every build rewrites when the revision changed), "unknown"
# outside a checkout; on the one file that writes it.
set(revision_dir ${CMAKE_CURRENT_BINARY_DIR}/generated_revision)
add_custom_target(driftflow_source_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${revision_dir}/source_revision.hpp -P ${PROJECT_SOURCE_DIR}/cmake/SourceRevision.cmake
  BYPRODUCTS ${revision_dir}/source_revision.hpp
  COMMENT "source revision")
add_dependencies(driftflow_session driftflow_source_revision)
target_include_directories(driftflow_session PRIVATE ${revision_dir})
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/session/run_provenance.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS DRIFTFLOW_VERSION_TEXT="${PROJECT_VERSION}"
  DRIFTFLOW_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  DRIFTFLOW_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

include(CMakePackageConfigHelpers)
install(TARGETS driftflow driftflow_cli EXPORT driftflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/driftflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${proto_hdrs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/driftflow)
install(FILES ${proto_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/driftflow/proto)
install(EXPORT driftflowTargets NAMESPACE driftflow::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/driftflow)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/driftflowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/driftflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/driftflow)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/driftflowConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/driftflowConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/driftflowConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/DriftflowPlugin.cmake
  ${PROJECT_SOURCE_DIR}/cmake/DriftflowWarnings.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/driftflow)
