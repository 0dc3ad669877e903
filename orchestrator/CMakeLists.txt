# swarm_orchestration: process supervision, metrics and reports, unit-testable without starting a swarm.
add_library(swarm_orchestration STATIC
  process.cpp
  control.cpp
  supervisor.cpp
  metrics.cpp
  trajectory.cpp
  summary.cpp
  timeline.cpp
  report.cpp
  domain_lock.cpp
  startup.cpp
  run.cpp)
target_include_directories(swarm_orchestration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_orchestration PUBLIC swarm_scenario swarm_controllers swarm_wire
  nlohmann_json::nlohmann_json spdlog::spdlog PRIVATE swarm_warnings)

add_executable(swarm main.cpp)
target_link_libraries(swarm PRIVATE swarm_orchestration swarm_warnings)
target_link_libraries(swarm PRIVATE CLI11::CLI11)

# `swarm report` runs orchestrator/report/plot_run.py with /usr/bin/python3. The build copies the script to
# build/share/swarm/, where swarm looks for it relative to its own executable (bin/../share/swarm/).
set(SWARM_REPORT_SCRIPT ${CMAKE_BINARY_DIR}/share/swarm/plot_run.py)
add_custom_command(OUTPUT ${SWARM_REPORT_SCRIPT}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/report/plot_run.py ${SWARM_REPORT_SCRIPT}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/plot_run.py
  COMMENT "Copying plot_run.py to share/swarm/")
add_custom_target(swarm_report_script DEPENDS ${SWARM_REPORT_SCRIPT})
add_dependencies(swarm swarm_report_script)
