# swarm_controllers: the onboard controllers, pure (readings in, actions out), registered by name.
# Depends on robot_agent/control_interface only: never on world/.
add_library(swarm_controllers STATIC
  controllers/registry.cpp
  controllers/spring_damper.cpp
  controllers/line_formation.cpp
  controllers/eye_bot_circle.cpp
  controllers/neighbours.cpp
  controllers/steering.cpp
  controllers/lattice.cpp
  controllers/circle_formation.cpp
  controllers/leader_following.cpp
  controllers/aggregation.cpp
  controllers/dispersion.cpp
  controllers/flocking.cpp
  controllers/footbot_diffusion.cpp)
target_include_directories(swarm_controllers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_controllers PUBLIC Eigen3::Eigen PRIVATE swarm_warnings)

# swarm_agent: one robot's process. The DDS face of a controller; it cannot tell a world server from a
# hardware bridge.
add_executable(swarm_agent
  node/main.cpp
  node/agent_node.cpp
  node/readings_filter.cpp)
target_link_libraries(swarm_agent PRIVATE swarm_controllers swarm_wire spdlog::spdlog nlohmann_json::nlohmann_json
                      swarm_warnings)
target_link_libraries(swarm_agent PRIVATE CLI11::CLI11)
