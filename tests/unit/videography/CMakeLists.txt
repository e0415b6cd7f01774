foreach(name ellipsoid shot target_model heuristic)
  swarmtrack_add_test(NAME videography_${name}_test SOURCES ${name}_test.cc
    DEPS swarmtrack::videography LABELS unit)
endforeach()

# The roadmap between shots (OMPL's RNG is used directly to show the roadmap ignores its global sequence).
swarmtrack_add_test(NAME videography_roadmap_test SOURCES roadmap_test.cc
  DEPS swarmtrack::videography swarmtrack_ompl LABELS unit)

# The LP export is read back with CBC's own LP reader.
swarmtrack_add_test(NAME videography_assignment_test SOURCES assignment_test.cc
  DEPS swarmtrack::videography PkgConfig::CBC LABELS unit)

swarmtrack_add_test(NAME videography_scenario_test SOURCES scenario_test.cc
  DEPS swarmtrack::videography_scenario LABELS unit)

# The `swarmtrack plan-shots` sub-command, compiled here on its own (like position_cli_test).
swarmtrack_add_test(NAME videography_plan_shots_cli_test
  SOURCES plan_shots_cli_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/../../../services/swarmtrack/plan_shots_command.cc
  DEPS swarmtrack::videography_scenario swarmtrack::report CLI11::CLI11 nlohmann_json::nlohmann_json LABELS unit)
target_include_directories(videography_plan_shots_cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../../services/swarmtrack)

# heavy: Ceres solves by the hundred; at -O0 under ASan they take minutes (deploy/test.sh skips them there).
swarmtrack_add_test(NAME videography_mpc_test SOURCES mpc_test.cc DEPS swarmtrack::videography LABELS unit heavy)

# The in-process flight on the overlap scenario (its first 40 s).
swarmtrack_add_test(NAME videography_flight_test SOURCES flight_test.cc DEPS swarmtrack::videography_scenario
  LABELS unit heavy)

# The step classes the in-process flight and the distributed services share.
swarmtrack_add_test(NAME videography_flight_steps_test SOURCES flight_steps_test.cc
  DEPS swarmtrack::videography_scenario swarmtrack::videography_wire LABELS unit heavy)
