swarmtrack_add_test(NAME protocol_admission_test SOURCES admission_test.cc DEPS swarmtrack::protocol)
