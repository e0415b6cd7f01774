if(NOT SWARMTRACK_WITH_DDS OR NOT TARGET swarmtrack-world)
  return()
endif()
# `swarmtrack record` through `launch --record` (domains 190, 191): every sample of every writer
# recorded (sequence numbers without gaps), the report from the file equal to the live one. 10 s of
# simulated time here; the issue's 60 s run is the same binary under the `scale` label.
swarmtrack_add_test(NAME recording_launch_record_test
  SOURCES launch_record_test.cc
  DEPS swarmtrack::recording swarmtrack::proto swarmtrack::report swarmtrack::transport nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 400)
add_dependencies(recording_launch_record_test swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control)
add_test(NAME recording_launch_record_60s COMMAND recording_launch_record_test --gtest_filter=*CycloneDds*)
set_tests_properties(recording_launch_record_60s PROPERTIES TIMEOUT 1800 LABELS "scale"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}"
  ENVIRONMENT "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin;SWARMTRACK_RECORD_DURATION_S=60;SWARMTRACK_RECORD_DOMAIN_OFFSET=2")
# The mixed-vendor case and the secured case run as tests of their own.
set_property(TEST recording_launch_record_test APPEND PROPERTY ENVIRONMENT "GTEST_FILTER=-*Mixed*:SecuredLaunchRecord.*")
# `launch --record --security` (domains 213-215), under label security: the recorder identity is a
# lockstep participant that may write its acknowledgement alone; the figures equal the unsecured run's.
add_test(NAME recording_launch_record_security COMMAND recording_launch_record_test
  --gtest_filter=SecuredLaunchRecord.*)
set_tests_properties(recording_launch_record_security PROPERTIES TIMEOUT 900 LABELS "security"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}"
  ENVIRONMENT "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
add_test(NAME recording_launch_record_mixed COMMAND recording_launch_record_test --gtest_filter=*Mixed*)
set_tests_properties(recording_launch_record_mixed PROPERTIES TIMEOUT 400 LABELS "integration"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}"
  ENVIRONMENT "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
# `swarmtrack replay --lockstep estimator` (domains 60-66): a recorded lockstep run's clock and sensing
# topics replayed into fresh estimator processes give the recorded estimates, bit for bit, on each
# vendor; one vehicle's observations left out, they do not; bad input is a clear error.
swarmtrack_add_test(NAME recording_replay_test
  SOURCES replay_test.cc
  DEPS swarmtrack::recording swarmtrack::proto swarmtrack::report swarmtrack::transport nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 900)
add_dependencies(recording_replay_test swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator
  swarmtrack-control)
# The secured case alone, under label security: record and replay with their own identities.
set_property(TEST recording_replay_test APPEND PROPERTY ENVIRONMENT "GTEST_FILTER=-SecuredReplay.*")
add_test(NAME recording_replay_security COMMAND recording_replay_test --gtest_filter=SecuredReplay.*)
set_tests_properties(recording_replay_security PROPERTIES TIMEOUT 600 LABELS "security"
  SKIP_REGULAR_EXPRESSION "${SWARMTRACK_TEST_SKIPPED_REGEX}"
  ENVIRONMENT "SWARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SWARMTRACK_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
# The third paper's flights (domains 227, 228; the brief's 243-248 are beyond DDS's 232): simulate --record and launch --record of the overlap
# scenario's first 20 s, the same channels, the report from each file equal to the live one, 0
# samples missed by the DDS recorder; the reference reader (@mcap/core) on the file, skipped
# without node.
if(TARGET swarmtrack-videography-world)
  swarmtrack_add_test(NAME recording_videography_test
    SOURCES videography_record_test.cc
    DEPS swarmtrack::recording swarmtrack::proto swarmtrack::report nlohmann_json::nlohmann_json
    LABELS integration
    TIMEOUT 600)
  add_dependencies(recording_videography_test swarmtrack swarmtrack-videography-planner swarmtrack-videography-world
    swarmtrack-videography-sensing swarmtrack-videography-drone)
endif()
