# tests for scenario/: the loader through its public face (test_scenario_loader.cpp) and the placement
# internals behind `distribute` (test_placement.cpp).
swarm_add_test(test_scenario_loader SOURCES test_scenario_loader.cpp test_placement.cpp test_scenario_faults.cpp
  test_scenario_arena.cpp LIBS swarm_scenario)
swarm_add_test(test_scenario_fuzz SOURCES test_scenario_fuzz.cpp LIBS swarm_scenario)
