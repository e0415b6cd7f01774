# The install as another project sees it: `cmake --install` into a temporary prefix, then
# deploy/examples/watch-swarm (plain C, Cyclone DDS, the installed IDL found through
# find_package(swarmtrack)) built against it and run beside a Cyclone DDS launch (domain 120).
add_test(NAME install_watch_swarm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/watch_swarm_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} 120)
set_tests_properties(install_watch_swarm PROPERTIES LABELS integration TIMEOUT 300)
