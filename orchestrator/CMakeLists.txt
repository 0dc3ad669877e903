# swarm_orchestration: process supervision, metrics and reports, unit-testable without starting a swarm.
add_library(swarm_orchestration STATIC
  process.cpp
  control.cpp
  supervisor.cpp
  metrics.cpp
  trajectory.cpp
  summary.cpp
  run.cpp)
target_include_directories(swarm_orchestration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_orchestration PUBLIC swarm_scenario swarm_controllers swarm_wire
  nlohmann_json::nlohmann_json spdlog::spdlog PRIVATE swarm_warnings)

add_executable(swarm main.cpp)
target_link_libraries(swarm PRIVATE swarm_orchestration swarm_warnings)
target_link_libraries(swarm PRIVATE CLI11::CLI11)
