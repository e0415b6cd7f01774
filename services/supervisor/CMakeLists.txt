# Process supervisor (no DDS): logs, restart with back-off, clean stop, death with the parent.
swarmtrack_add_library(NAME supervisor
  SOURCES src/supervisor.cc src/cpu_usage.cc
  DEPS swarmtrack::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
