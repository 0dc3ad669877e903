# Tests of robot_agent: the controllers as pure units (hand-computed values), the registry, and closed loops
# against tiny fake worlds inside the tests (no world server, no DDS, no process started).
swarm_add_test(test_spring_damper SOURCES test_spring_damper.cpp LIBS swarm_controllers)
swarm_add_test(test_line_formation SOURCES test_line_formation.cpp LIBS swarm_controllers)
swarm_add_test(test_eye_bot_circle SOURCES test_eye_bot_circle.cpp LIBS swarm_controllers)
swarm_add_test(test_registry SOURCES test_registry.cpp LIBS swarm_controllers)
swarm_add_test(test_line_formation_closed_loop SOURCES test_line_formation_closed_loop.cpp LIBS swarm_controllers
  TIMEOUT 120)
swarm_add_test(test_eye_bot_circle_closed_loop SOURCES test_eye_bot_circle_closed_loop.cpp LIBS swarm_controllers)
# The behaviours (lattice, foot-bot circle, leader following, aggregation, dispersion, flocking): one binary of
# pure-unit tests and one of closed loops in the fake world of fake_world.hpp; each source mirrors a controller.
swarm_add_test(test_behaviours LIBS swarm_controllers SOURCES
  test_neighbours.cpp test_lattice.cpp test_circle_formation.cpp test_leader_following.cpp test_aggregation.cpp
  test_dispersion.cpp test_flocking.cpp)
swarm_add_test(test_behaviours_closed_loop LIBS swarm_controllers SOURCES
  test_lattice_closed_loop.cpp test_circle_formation_closed_loop.cpp test_leader_following_closed_loop.cpp
  test_aggregation_closed_loop.cpp test_dispersion_closed_loop.cpp test_flocking_closed_loop.cpp)
swarm_add_test(test_footbot_diffusion SOURCES test_footbot_diffusion.cpp LIBS swarm_controllers)
# Whose readings an agent takes: the agent node's writer filter, pure (GUIDs given by hand), and the run token's
# text forms from the wire layer.
swarm_add_test(test_readings_filter SOURCES test_readings_filter.cpp ${PROJECT_SOURCE_DIR}/robot_agent/node/readings_filter.cpp
  LIBS swarm_wire)
