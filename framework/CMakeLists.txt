# libdriftflow: the only place the protobuf messages are generated and
# linked, so the host and every plugin share one copy of each descriptor.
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

file(GLOB core_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(driftflow SHARED ${core_srcs} ${proto_srcs})
add_library(driftflow::driftflow ALIAS driftflow)
set_target_properties(driftflow PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(driftflow PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${proto_out}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(driftflow
  PUBLIC protobuf::libprotobuf Boost::headers Eigen3::Eigen
  PRIVATE Boost::filesystem PkgConfig::ZMQ Threads::Threads nlohmann_json::nlohmann_json
    ${CMAKE_DL_LIBS})
target_compile_definitions(driftflow PRIVATE
  DRIFTFLOW_BUILD_PLUGIN_DIR="${DRIFTFLOW_BUILD_PLUGIN_DIR}"
  DRIFTFLOW_VERSION="${PROJECT_VERSION}")
# The host side (registry, graph model, engine) for the CLI and the tests;
# plugins never see it.
add_library(driftflow_host INTERFACE)
add_library(driftflow::host ALIAS driftflow_host)
target_include_directories(driftflow_host INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src/core)
target_link_libraries(driftflow_host INTERFACE driftflow PkgConfig::ZMQ)

# Warnings as errors on our sources only; generated code is protoc's.
set_source_files_properties(${core_srcs} PROPERTIES COMPILE_OPTIONS "-Wall;-Wextra;-Wpedantic;-Werror")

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
