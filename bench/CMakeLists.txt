# Benchmarks: run on demand (bench/run), never as timed unit tests.

# bench_world: the world alone (no DDS, no agents) on experiments/diffusion_<N>.argos, with the per-stage profile.
add_executable(bench_world world_bench.cpp)
target_include_directories(bench_world PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_world PRIVATE swarm_world_sim swarm_scenario swarm_controllers CLI11::CLI11 nlohmann_json::nlohmann_json
  swarm_warnings)
target_compile_definitions(bench_world PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SWARM_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
