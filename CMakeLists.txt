cmake_minimum_required(VERSION 3.22)
project(swarm VERSION 0.1.0 LANGUAGES CXX)

# A distributed co-simulator for robot swarms: one world server, one process per robot, Fast DDS between them.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SWARM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SWARM_BUILD_BENCH "Build the benchmarks" ON)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(box2d REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Project-wide warnings for our own code (generated IDL code is compiled without them).
add_library(swarm_warnings INTERFACE)
target_compile_options(swarm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

add_subdirectory(idl)        # the wire contract: IDL types, topic names, QoS, participants
add_subdirectory(scenario)   # the ARGoS-style scenario format, loaded and validated once
add_subdirectory(world)      # swarm_world: physics, sensors, media, the lockstep barrier
add_subdirectory(robot_agent) # swarm_agent: one robot's onboard controller
add_subdirectory(orchestrator) # swarm: start, watch, stop, report

if(SWARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SWARM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
