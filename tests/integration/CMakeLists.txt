# Integration tests: real `swarm`, `swarm_world` and `swarm_agent` processes over real Fast DDS. They run
# one at a time (RUN_SERIAL) so their process and /dev/shm checks see only their own processes.
swarm_add_test(test_thesis_run SOURCES test_thesis_run.cpp LIBS swarm_orchestration swarm_wire TIMEOUT 600 SERIAL)
swarm_add_test(test_cli_errors SOURCES test_cli_errors.cpp LIBS swarm_orchestration swarm_wire TIMEOUT 120 SERIAL)
add_dependencies(test_thesis_run swarm swarm_world swarm_agent)
add_dependencies(test_cli_errors swarm swarm_world swarm_agent)
swarm_add_test(test_faults SOURCES test_faults.cpp LIBS swarm_orchestration swarm_wire TIMEOUT 300 SERIAL)
add_dependencies(test_faults swarm swarm_world swarm_agent)
swarm_add_test(test_rogue_publisher SOURCES test_rogue_publisher.cpp LIBS swarm_orchestration swarm_wire TIMEOUT 300 SERIAL)
add_dependencies(test_rogue_publisher swarm swarm_world swarm_agent)
swarm_add_test(test_duplicate_agent SOURCES test_duplicate_agent.cpp LIBS swarm_orchestration swarm_wire TIMEOUT 300 SERIAL)
add_dependencies(test_duplicate_agent swarm swarm_world swarm_agent)
swarm_add_test(test_network_impairment SOURCES test_network_impairment.cpp LIBS swarm_orchestration swarm_wire TIMEOUT 400 SERIAL)
add_dependencies(test_network_impairment swarm swarm_world swarm_agent)
