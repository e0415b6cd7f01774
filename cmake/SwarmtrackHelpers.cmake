# Helpers shared by every component: one way to declare a library, an executable and a test.

set(SWARMTRACK_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion -Wsign-conversion
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)

function(swarmtrack_target_defaults target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${SWARMTRACK_WARNING_FLAGS}>)
  if(SWARMTRACK_WERROR)
    target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
  endif()
  if(SWARMTRACK_SANITIZE STREQUAL "thread")
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  elseif(SWARMTRACK_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# swarmtrack_add_library(NAME name SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Creates swarmtrack_<name> with alias swarmtrack::<name>; public headers live in
# ${CMAKE_CURRENT_SOURCE_DIR}/include, implementation in src/.
function(swarmtrack_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target swarmtrack_${ARG_NAME})
  if(ARG_SOURCES)
    add_library(${target} STATIC ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${ARG_NAME})
    swarmtrack_target_defaults(${target})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME})
  endif()
  add_library(swarmtrack::${ARG_NAME} ALIAS ${target})
  install(TARGETS ${target} EXPORT swarmtrackTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    OPTIONAL)
endfunction()

# swarmtrack_add_executable(NAME name SOURCES ... [DEPS ...])
function(swarmtrack_add_executable)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  swarmtrack_target_defaults(${ARG_NAME})
  install(TARGETS ${ARG_NAME} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# swarmtrack_add_test(NAME name SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s] [RESOURCE_LOCK r])
# A GoogleTest binary registered with CTest; LABELS are e.g. unit, integration, fault. It links the
# test support library (tests/support) and its main(), which prints SWARMTRACK_TEST_SKIPPED_REGEX's
# line when a test was skipped and none failed: CTest then reports the binary as skipped.
set(SWARMTRACK_TEST_SKIPPED_REGEX "swarmtrack-test: [0-9]+ of [0-9]+ tests skipped")
# A test's CTest timeout is for a build without sanitizers; under one (ASan+UBSan at -O0, TSan) the
# same test runs several times slower, so its timeout is multiplied by this (ctest --timeout applies
# only to a test without a TIMEOUT of its own).
if(SWARMTRACK_SANITIZE)
  set(SWARMTRACK_TEST_TIMEOUT_FACTOR 3)
else()
  set(SWARMTRACK_TEST_TIMEOUT_FACTOR 1)
endif()
function(swarmtrack_add_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT;RESOURCE_LOCK" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} swarmtrack::test_support swarmtrack_test_main
    GTest::gtest GTest::gmock)
  swarmtrack_target_defaults(${ARG_NAME})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${SWARMTRACK_TEST_TIMEOUT_FACTOR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
    SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}"
    ENVIRONMENT "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
  if(ARG_RESOURCE_LOCK)
    set_tests_properties(${ARG_NAME} PROPERTIES RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
endfunction()
