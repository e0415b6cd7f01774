swarmtrack_add_test(NAME recording_mcap_test SOURCES mcap_test.cc DEPS swarmtrack::recording LABELS unit)

# Protobuf mirrors against the IDL (reads idl/ and proto/ from the source tree), and the schemas we
# embed.
swarmtrack_add_test(NAME recording_proto_mirror_test SOURCES proto_mirror_test.cc
  DEPS swarmtrack::run_recording LABELS unit)
target_compile_definitions(recording_proto_mirror_test PRIVATE SWARMTRACK_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# simulate --record, then the report from the recording alone equals the live report.
swarmtrack_add_test(NAME recording_run_test SOURCES run_recording_test.cc
  DEPS swarmtrack::run_recording swarmtrack::report LABELS unit)
target_compile_definitions(recording_run_test PRIVATE SWARMTRACK_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Our files read by the MCAP reference reader (@mcap/core, Node) and decoded with their embedded
# schemas (protobufjs). Installs nothing: deploy/install-deps.sh runs `npm ci` in
# tests/tools/mcap-check; without node or those modules the test is skipped (exit 77) and says why.
if(TARGET swarmtrack)
  add_test(NAME recording_reference_reader_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reference_reader_test.sh $<TARGET_FILE:swarmtrack>
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(recording_reference_reader_test PROPERTIES LABELS unit TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
