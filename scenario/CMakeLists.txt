# swarm_scenario: the ARGoS-style scenario format, read, validated and resolved (distribute) once.
# scenario.hpp is the face; xml_reader and placement are internals.
add_library(swarm_scenario STATIC
  scenario.cpp
  catalog.cpp
  xml_reader.cpp
  placement.cpp)
target_include_directories(swarm_scenario PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_scenario PUBLIC Eigen3::Eigen PRIVATE tinyxml2::tinyxml2 swarm_warnings)
