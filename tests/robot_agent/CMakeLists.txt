# Tests of robot_agent: the controllers as pure units (hand-computed values), the registry, and closed loops
# against tiny fake worlds inside the tests (no world server, no DDS, no process started).
swarm_add_test(test_spring_damper SOURCES test_spring_damper.cpp LIBS swarm_controllers)
swarm_add_test(test_line_formation SOURCES test_line_formation.cpp LIBS swarm_controllers)
swarm_add_test(test_eye_bot_circle SOURCES test_eye_bot_circle.cpp LIBS swarm_controllers)
swarm_add_test(test_registry SOURCES test_registry.cpp LIBS swarm_controllers)
swarm_add_test(test_line_formation_closed_loop SOURCES test_line_formation_closed_loop.cpp LIBS swarm_controllers
  TIMEOUT 120)
swarm_add_test(test_eye_bot_circle_closed_loop SOURCES test_eye_bot_circle_closed_loop.cpp LIBS swarm_controllers)
