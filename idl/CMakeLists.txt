# The wire contract: IDL compiled by fastddsgen at build time (never committed), plus the one place where
# topic names and QoS are written down, and the participant factory shared by every process.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/swarm_msgs.idl)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/swarm_msgs)
set(GEN_SOURCES
  ${GEN_DIR}/swarm_msgs.cxx
  ${GEN_DIR}/swarm_msgsPubSubTypes.cxx)
set(GEN_HEADERS
  ${GEN_DIR}/swarm_msgs.h
  ${GEN_DIR}/swarm_msgsPubSubTypes.h)

add_custom_command(
  OUTPUT ${GEN_SOURCES} ${GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
  COMMAND ${FASTDDSGEN} -typeros2 -replace -d ${GEN_DIR} ${IDL_FILE}
  DEPENDS ${IDL_FILE}
  COMMENT "fastddsgen -typeros2 swarm_msgs.idl"
  VERBATIM)

# The world <-> orchestrator control types (swarm_control.idl), generated the same way into the same library,
# so that swarm_msgs.h, which every agent includes, does not change with them.
set(CONTROL_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/swarm_control.idl)
set(CONTROL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/swarm_control)
set(CONTROL_GEN_SOURCES
  ${CONTROL_GEN_DIR}/swarm_control.cxx
  ${CONTROL_GEN_DIR}/swarm_controlPubSubTypes.cxx)
set(CONTROL_GEN_HEADERS
  ${CONTROL_GEN_DIR}/swarm_control.h
  ${CONTROL_GEN_DIR}/swarm_controlPubSubTypes.h)
add_custom_command(
  OUTPUT ${CONTROL_GEN_SOURCES} ${CONTROL_GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CONTROL_GEN_DIR}
  COMMAND ${FASTDDSGEN} -typeros2 -replace -d ${CONTROL_GEN_DIR} ${CONTROL_IDL_FILE}
  DEPENDS ${CONTROL_IDL_FILE}
  COMMENT "fastddsgen -typeros2 swarm_control.idl"
  VERBATIM)

add_library(swarm_msgs STATIC ${GEN_SOURCES} ${CONTROL_GEN_SOURCES})
target_include_directories(swarm_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(swarm_msgs PUBLIC fastrtps fastcdr)
set_target_properties(swarm_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(swarm_wire STATIC
  qos.cpp
  participant.cpp
  fastdds_thread_id.cpp
  shm_cleanup.cpp)
target_include_directories(swarm_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_wire PUBLIC swarm_msgs fastrtps fastcdr spdlog::spdlog PRIVATE swarm_warnings)
