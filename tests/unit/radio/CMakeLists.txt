swarmtrack_add_test(NAME radio_test SOURCES radio_test.cc DEPS swarmtrack::radio)
