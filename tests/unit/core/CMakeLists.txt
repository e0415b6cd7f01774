swarmtrack_add_test(NAME core_random_test SOURCES random_test.cc DEPS swarmtrack::core)
