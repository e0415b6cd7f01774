if(NOT TARGET swarmtrack::supervisor)
  return()
endif()
swarmtrack_add_test(NAME supervisor_test
  SOURCES supervisor_test.cc
  DEPS swarmtrack::supervisor nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 60)
swarmtrack_add_test(NAME supervisor_cpu_usage_test
  SOURCES cpu_usage_test.cc
  DEPS swarmtrack::supervisor
  LABELS unit TIMEOUT 60)
