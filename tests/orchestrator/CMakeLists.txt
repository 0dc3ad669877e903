swarm_add_test(test_metrics SOURCES test_metrics.cpp LIBS swarm_orchestration)
swarm_add_test(test_trajectory SOURCES test_trajectory.cpp LIBS swarm_orchestration)
swarm_add_test(test_process SOURCES test_process.cpp LIBS swarm_orchestration)
swarm_add_test(test_timeline SOURCES test_timeline.cpp LIBS swarm_orchestration)
swarm_add_test(test_summary SOURCES test_summary.cpp LIBS swarm_orchestration)
swarm_add_test(test_domain_lock SOURCES test_domain_lock.cpp LIBS swarm_orchestration)
swarm_add_test(test_startup_messages SOURCES test_startup_messages.cpp LIBS swarm_orchestration)
swarm_add_test(test_control SOURCES test_control.cpp LIBS swarm_orchestration)
# Starts the real `swarm report` and /usr/bin/python3 (no swarm, no DDS).
swarm_add_test(test_report SOURCES test_report.cpp LIBS swarm_orchestration TIMEOUT 300)
add_dependencies(test_report swarm)
# `swarm run --report` end to end: real processes over real DDS, one at a time like tests/integration.
swarm_add_test(test_run_outputs SOURCES test_run_outputs.cpp LIBS swarm_orchestration swarm_wire TIMEOUT 300 SERIAL)
add_dependencies(test_run_outputs swarm swarm_world swarm_agent)
