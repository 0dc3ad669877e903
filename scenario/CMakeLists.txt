add_library(swarm_scenario STATIC
  scenario.cpp)
target_include_directories(swarm_scenario PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_scenario PUBLIC Eigen3::Eigen PRIVATE tinyxml2::tinyxml2 swarm_warnings)
