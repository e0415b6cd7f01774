# What the tests share (environment, files, temporary directories, child processes) and the main()
# of every test binary (with the tests). Not installed; the benchmarks link it too.
add_library(swarmtrack_test_support STATIC src/support.cc)
target_include_directories(swarmtrack_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
swarmtrack_target_defaults(swarmtrack_test_support)
add_library(swarmtrack::test_support ALIAS swarmtrack_test_support)

# Object library: main() must be linked in, not picked from an archive after gtest's.
if(SWARMTRACK_BUILD_TESTS)
  add_library(swarmtrack_test_main OBJECT src/main.cc)
  target_link_libraries(swarmtrack_test_main PRIVATE GTest::gtest)
  swarmtrack_target_defaults(swarmtrack_test_main)
endif()
