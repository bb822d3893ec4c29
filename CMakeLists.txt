cmake_minimum_required(VERSION 3.25)
project(driftflow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# GCC 12 at -O2 vectorizes only loops that need no remainder handling; the
# element-wise kernels (widening f32, subtracting a mean, finiteness checks)
# need the cost model -O3 uses. Element-wise vectorization changes no
# result (reductions stay in order). Not -O3 itself: its inlining brings
# GCC 12's bogus -Wrestrict reports on std::string.
# (Clang, used for the fuzz targets, vectorizes these at -O2 already.)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -fvect-cost-model=dynamic -g -DNDEBUG" CACHE STRING "" FORCE)
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -fvect-cost-model=dynamic -DNDEBUG" CACHE STRING "" FORCE)
endif()

option(DRIFTFLOW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DRIFTFLOW_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DRIFTFLOW_BUILD_BENCH "Build the Google Benchmark suites" ON)
# For working on a few plugins at a time: a regex over plugin folder names
# (plugins/<name>, tests/<name>, bench/<name>); empty builds everything.
set(DRIFTFLOW_ONLY "" CACHE STRING "Build only the plugins/tests/benches whose folder matches this regex")

include(GNUInstallDirs)
include(cmake/DriftflowWarnings.cmake)
option(DRIFTFLOW_TSAN "Build with ThreadSanitizer (make test-tsan: engine and network tests)" OFF)
if(DRIFTFLOW_SANITIZE AND DRIFTFLOW_TSAN)
  message(FATAL_ERROR "DRIFTFLOW_SANITIZE (ASan+UBSan) and DRIFTFLOW_TSAN cannot be combined")
endif()
if(DRIFTFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # A Debug build is -O0, where every Eigen expression is a chain of calls
  # and the identifier runs ~200x slower than at -O2 (the regression graph
  # took over 300 s). -O1 is what ASan's own documentation recommends: the
  # same reports, assertions still on, a few times the speed of -O0.
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    add_compile_options(-O1)
    # At -O1 with ASan's instrumentation GCC 12 reports uninitialized reads
    # inside libstdc++'s <regex> and std::function that are not there (known
    # false positives of -Wmaybe-uninitialized, which depend on the optimizer);
    # the normal build keeps the warning as an error.
    add_compile_options(-Wno-error=maybe-uninitialized)
  endif()
endif()
if(DRIFTFLOW_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Protobuf REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options filesystem)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
find_package(Threads REQUIRED)
# JSON results (identify.json, allan.json, ...): see README "Dependencies".
find_package(nlohmann_json 3.11 REQUIRED)
# SHA-256 of published result files (run.json): see README "Dependencies".
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

# Every plugin lands in one folder of the build tree so the registry finds
# them without configuration (search order: --plugin-path, env, build, prefix).
set(DRIFTFLOW_BUILD_PLUGIN_DIR "${CMAKE_BINARY_DIR}/plugins")
set(DRIFTFLOW_INSTALL_PLUGIN_DIR "${CMAKE_INSTALL_LIBDIR}/driftflow/plugins")

include(cmake/DriftflowPlugin.cmake)
include(cmake/DriftflowSubdirs.cmake)
add_subdirectory(framework)
add_subdirectory(libs/svg_plot)

# Plugins are discovered: adding plugins/<name>/CMakeLists.txt is all it takes.
driftflow_add_subdirs("${CMAKE_SOURCE_DIR}/plugins")
# After the plugins: the emulator links serial_source's core.
add_subdirectory(tools/serial_emulator)

if(DRIFTFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python package. Not in sanitizer builds: an instrumented extension
# cannot load into the uninstrumented interpreter (docs/python.md).
if(NOT DRIFTFLOW_SANITIZE AND NOT DRIFTFLOW_TSAN AND DRIFTFLOW_ONLY STREQUAL "")
  add_subdirectory(python)
endif()
if(DRIFTFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)  # libFuzzer targets; empty unless -DDRIFTFLOW_FUZZ=ON (fuzz/CMakeLists.txt)
