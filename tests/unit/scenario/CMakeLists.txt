swarmtrack_add_test(NAME scenario_test SOURCES scenario_test.cc DEPS swarmtrack::scenario)
