# Unit tests of the pure world models (no DDS, no Box2D): one binary per source, mirroring world/.
swarm_add_test(test_foot_bot_drive SOURCES test_foot_bot_drive.cpp LIBS swarm_world_models)
swarm_add_test(test_eye_bot_airframe SOURCES test_eye_bot_airframe.cpp LIBS swarm_world_models)
swarm_add_test(test_obstacles SOURCES test_obstacles.cpp LIBS swarm_world_models)
swarm_add_test(test_proximity SOURCES test_proximity.cpp LIBS swarm_world_models)
swarm_add_test(test_positioning SOURCES test_positioning.cpp LIBS swarm_world_models)
swarm_add_test(test_rab_medium SOURCES test_rab_medium.cpp LIBS swarm_world_models)

# world simulation tests (lead)
swarm_add_test(test_impairment SOURCES test_impairment.cpp LIBS swarm_world_models)
swarm_add_test(test_world SOURCES test_world.cpp LIBS swarm_world_sim)
swarm_add_test(test_ground_physics SOURCES test_ground_physics.cpp LIBS swarm_world_sim)
swarm_add_test(test_latency_histogram SOURCES test_latency_histogram.cpp LIBS swarm_world_models)

# issue 3: floor and ground sensors, omnidirectional camera, the world's devices, --list, leds.csv
swarm_add_test(test_ground SOURCES test_ground.cpp LIBS swarm_world_models)
swarm_add_test(test_omnidirectional_camera SOURCES test_omnidirectional_camera.cpp LIBS swarm_world_models)
swarm_add_test(test_world_devices SOURCES test_world_devices.cpp LIBS swarm_world_sim)
swarm_add_test(test_network_link SOURCES test_network_link.cpp LIBS swarm_world_models swarm_scenario)
swarm_add_test(test_fault_gate SOURCES test_fault_gate.cpp LIBS swarm_scenario)
