swarmtrack_add_test(NAME core_random_test SOURCES random_test.cc DEPS swarmtrack::core)
swarmtrack_add_test(NAME core_clock_test SOURCES clock_test.cc DEPS swarmtrack::core)
swarmtrack_add_test(NAME core_result_test SOURCES result_test.cc DEPS swarmtrack::core)
