swarmtrack_add_test(NAME sim_simulation_test SOURCES simulation_test.cc DEPS swarmtrack::sim TIMEOUT 600)
swarmtrack_add_test(NAME sim_models_test SOURCES models_test.cc DEPS swarmtrack::sim swarmtrack::protocol)
swarmtrack_add_test(NAME sim_process_steps_test SOURCES process_steps_test.cc DEPS swarmtrack::sim)
