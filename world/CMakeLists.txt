# swarm_world_models: the pure robot, sensor and medium models (no DDS, no Box2D), unit-tested alone.
add_library(swarm_world_models STATIC
  models/foot_bot_drive.cpp
  models/eye_bot_airframe.cpp
  sensors/obstacles.cpp
  sensors/proximity.cpp
  sensors/positioning.cpp
  sensors/ground.cpp
  sensors/omnidirectional_camera.cpp
  media/rab_medium.cpp)
target_include_directories(swarm_world_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_world_models PUBLIC Eigen3::Eigen PRIVATE swarm_warnings)

# swarm_world_sim: the world itself (Box2D ground physics + airframes + sensing + media), stepped as a recipe
# with a profile. Still no DDS: the benchmarks and the in-process tests drive it directly.
add_library(swarm_world_sim STATIC
  physics/ground_physics.cpp
  world.cpp
  catalog.cpp
  server/led_log.cpp)
target_include_directories(swarm_world_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_world_sim PUBLIC swarm_world_models swarm_scenario box2d::box2d spdlog::spdlog
  PRIVATE swarm_warnings)

# swarm_world: the world server process, the DDS face of swarm_world_sim and the lockstep barrier.
add_executable(swarm_world
  server/main.cpp
  server/world_server.cpp
  server/pose_log.cpp)
target_link_libraries(swarm_world PRIVATE swarm_world_sim swarm_wire nlohmann_json::nlohmann_json
  swarm_warnings)
target_link_libraries(swarm_world PRIVATE CLI11::CLI11)
