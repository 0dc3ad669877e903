# The wire contract: IDL compiled by fastddsgen at build time (never committed), plus the one place where
# topic names and QoS are written down, and the participant factory shared by every process.
find_program(FASTDDSGEN fastddsgen REQUIRED)

# fastddsgen -typeros2 of idl/<name>.idl into generated/<name>/; the generated sources go into <out_var>.
function(swarm_generate_idl name out_var)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/generated/${name})
  set(sources ${dir}/${name}.cxx ${dir}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${sources} ${dir}/${name}.h ${dir}/${name}PubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND ${FASTDDSGEN} -typeros2 -replace -d ${dir} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen -typeros2 ${name}.idl"
    VERBATIM)
  set(${out_var} ${sources} PARENT_SCOPE)
endfunction()

# The wire types every process includes, and the world <-> orchestrator control types (swarm_control.idl) apart
# from them, in the same library, so that swarm_msgs.h, which every agent includes, does not change with those.
swarm_generate_idl(swarm_msgs GEN_SOURCES)
swarm_generate_idl(swarm_control CONTROL_GEN_SOURCES)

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
