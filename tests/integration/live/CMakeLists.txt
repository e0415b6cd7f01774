# sanitize_dds (deploy/test.sh's ASan stage): live_view_test and live_view_replay_test, the live view
# server's I/O thread in simulate and replay (~10-20 s each under ASan). tsan_cli: those two and
# live_view_videography_launch_test, the server in a launch's recorder (~4-22 s each under TSan), by
# hand, not in CI: a TSan build of the CLI is ~600 s of CPU more (README "Tests and CI"). Not named
# sanitize_thread_*: ctest -L is a regular expression, and the stage's -L sanitize_thread would run them.
# simulate --foxglove watched by the Foxglove WebSocket reference client (@foxglove/ws-protocol,
# Node; installed by deploy/install-deps.sh into tests/tools/mcap-check). Without node or those
# modules the test is skipped (exit 77) and says why. Loopback TCP only, no DDS.
if(TARGET swarmtrack)
  add_test(NAME live_view_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.sh $<TARGET_FILE:swarmtrack> ${PROJECT_SOURCE_DIR})
  set_tests_properties(live_view_test PROPERTIES LABELS "integration;sanitize_dds;tsan_cli" TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
# The same through `launch --foxglove` (the recorder serves it; DDS domain 71).
if(TARGET swarmtrack AND TARGET swarmtrack-world)
  add_test(NAME live_view_launch_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.sh $<TARGET_FILE:swarmtrack> ${PROJECT_SOURCE_DIR} launch 71)
  set_tests_properties(live_view_launch_test PROPERTIES LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
# `replay FILE --foxglove`: a recorded run replayed live, without DDS and while publishing on DDS
# (Fast DDS, domain 205); every frame compared with the file's message.
if(TARGET swarmtrack AND TARGET swarmtrack-world)
  add_test(NAME live_view_replay_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.sh $<TARGET_FILE:swarmtrack> ${PROJECT_SOURCE_DIR} replay 205)
  set_tests_properties(live_view_replay_test PROPERTIES LABELS "integration;sanitize_dds;tsan_cli" TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
# A videography flight (third paper) served live: `simulate --foxglove` and `launch --foxglove`
# (the recorder serves it; Fast DDS, domain 226), channels equal to the file's.
if(TARGET swarmtrack)
  add_test(NAME live_view_videography_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.sh $<TARGET_FILE:swarmtrack> ${PROJECT_SOURCE_DIR} videography)
  set_tests_properties(live_view_videography_test PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
if(TARGET swarmtrack AND TARGET swarmtrack-videography-world)
  add_test(NAME live_view_videography_launch_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.sh $<TARGET_FILE:swarmtrack> ${PROJECT_SOURCE_DIR}
            videography-launch 226)
  set_tests_properties(live_view_videography_launch_test PROPERTIES LABELS "integration;tsan_cli" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
