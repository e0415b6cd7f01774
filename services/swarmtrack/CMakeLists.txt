set(swarmtrack_cli_deps swarmtrack::sim swarmtrack::report swarmtrack::scenario swarmtrack::run_recording swarmtrack::live CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET swarmtrack_chameleon)
  list(APPEND swarmtrack_cli_deps swarmtrack::chameleon)
endif()
set(swarmtrack_cli_sources main.cc simulate_command.cc position_command.cc report_command.cc plan_shots_command.cc simulate_videography_command.cc videography_report.cc live_view.cc run_sinks.cc)
list(APPEND swarmtrack_cli_deps swarmtrack::videography_scenario swarmtrack::videography_recording)
if(SWARMTRACK_WITH_DDS)
  list(APPEND swarmtrack_cli_sources launch_command.cc host_plan.cc vehicle_command.cc world_command.cc
       netlab_command.cc compose_command.cc security_command.cc record_command.cc record_videography.cc
       wire_messages.cc replay_command.cc)
  list(APPEND swarmtrack_cli_deps swarmtrack::transport swarmtrack::supervisor swarmtrack::service)  # discovery modes (LoopbackHasMulticast)
endif()
swarmtrack_add_executable(NAME swarmtrack
  SOURCES ${swarmtrack_cli_sources}
  DEPS ${swarmtrack_cli_deps})
if(SWARMTRACK_WITH_DDS)
  target_compile_definitions(swarmtrack PRIVATE SWARMTRACK_HAVE_LAUNCH)
endif()
if(SWARMTRACK_WITH_DDS)
  # `swarmtrack security init` runs this script from its own directory (build tree and install alike).
  foreach(script swarmtrack-security-init swarmtrack-security-revoke)
    configure_file(${PROJECT_SOURCE_DIR}/deploy/security/${script} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${script} COPYONLY)
    install(PROGRAMS ${PROJECT_SOURCE_DIR}/deploy/security/${script} DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
endif()
