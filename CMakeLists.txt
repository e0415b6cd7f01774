cmake_minimum_required(VERSION 3.22)
# C is needed for Cyclone DDS's idlc output (C99); see idl/CMakeLists.txt.
project(swarmtrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SWARMTRACK_WERROR "Treat compiler warnings as errors" OFF)
set(SWARMTRACK_SANITIZE OFF CACHE STRING "OFF, address (AddressSanitizer + UndefinedBehaviorSanitizer; ON: the same) or thread (ThreadSanitizer)")
option(SWARMTRACK_BUILD_TESTS "Build the tests" ON)
option(SWARMTRACK_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SWARMTRACK_WITH_DDS "Build the DDS transports and services (Fast DDS, Cyclone DDS)" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(SwarmtrackHelpers)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Under ASan (__SANITIZE_ADDRESS__) Eigen 3.4 stops trusting glibc's 16-byte malloc alignment and
# allocates with an offset of its own. The Debian libraries that share Eigen's templates with us
# (OMPL, Ceres) were built without ASan and free such memory with free(): our executables export
# their copies of those templates, OMPL uses them, and ASan stops at a bad-free in its projection's
# destructor (videography roadmap). ASan's malloc aligns to 16 too; Eigen asserts it in Debug builds.
if(SWARMTRACK_SANITIZE AND NOT SWARMTRACK_SANITIZE STREQUAL "thread")
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)

if(SWARMTRACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# Protobuf messages of recordings (before common/: common/recording uses them).
add_subdirectory(proto)
# The IDL files (the vendors' types are generated in their backend folders, common/transport/src/*).
add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
# The tests' support library (child processes, files, environment) serves the benchmarks too.
if(SWARMTRACK_BUILD_TESTS OR SWARMTRACK_BUILD_BENCHMARKS)
  add_subdirectory(tests/support)
endif()
if(SWARMTRACK_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SWARMTRACK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# find_package(swarmtrack) support
include(CMakePackageConfigHelpers)
if(TARGET swarmtrack_chameleon)
  set(SWARMTRACK_HAS_CHAMELEON ON)
else()
  set(SWARMTRACK_HAS_CHAMELEON OFF)
endif()
# swarmtrack_IDL_DIR: the installed IDL files, for programs of other projects that speak to a swarm
# (deploy/examples/watch-swarm).
set(SWARMTRACK_INSTALL_IDL_DIR ${CMAKE_INSTALL_DATADIR}/swarmtrack/idl)
configure_package_config_file(cmake/swarmtrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/swarmtrackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swarmtrack
  PATH_VARS SWARMTRACK_INSTALL_IDL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/swarmtrackConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT swarmtrackTargets NAMESPACE swarmtrack::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swarmtrack)
install(FILES ${PROJECT_BINARY_DIR}/swarmtrackConfig.cmake
  ${PROJECT_BINARY_DIR}/swarmtrackConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swarmtrack)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmtrack/scenarios)
