set(swarmtrack_cli_deps swarmtrack::sim swarmtrack::report swarmtrack::scenario CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET swarmtrack_chameleon)
  list(APPEND swarmtrack_cli_deps swarmtrack::chameleon)
endif()
set(swarmtrack_cli_sources main.cc simulate_command.cc position_command.cc)
if(SWARMTRACK_WITH_DDS)
  list(APPEND swarmtrack_cli_sources launch_command.cc security_command.cc)
  list(APPEND swarmtrack_cli_deps swarmtrack::transport)  # discovery modes (LoopbackHasMulticast)
endif()
swarmtrack_add_executable(NAME swarmtrack
  SOURCES ${swarmtrack_cli_sources}
  DEPS ${swarmtrack_cli_deps})
if(SWARMTRACK_WITH_DDS)
  target_compile_definitions(swarmtrack PRIVATE SWARMTRACK_HAVE_LAUNCH)
endif()
if(SWARMTRACK_WITH_DDS)
  # `swarmtrack security init` runs this script from its own directory (build tree and install alike).
  configure_file(${PROJECT_SOURCE_DIR}/deploy/security/swarmtrack-security-init
    ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/swarmtrack-security-init COPYONLY)
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/deploy/security/swarmtrack-security-init DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
