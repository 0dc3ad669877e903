# Tests mirror the sources: tests/world/test_rab_medium.cpp tests world/media/rab_medium.cpp, and so on.
# Unit tests start no process; tests/integration starts real processes over real DDS.
find_package(GTest REQUIRED)
include(GoogleTest)

set(SWARM_TEST_OUTPUT_DIR ${CMAKE_BINARY_DIR}/tests)

# swarm_add_test(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [TIMEOUT seconds] [SERIAL])
function(swarm_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main swarm_warnings)
  target_compile_definitions(${name} PRIVATE
    SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SWARM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${SWARM_TEST_OUTPUT_DIR})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 60)
  endif()
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL ${serial})
endfunction()

add_subdirectory(idl)
add_subdirectory(scenario)
add_subdirectory(world)
add_subdirectory(robot_agent)
add_subdirectory(orchestrator)
add_subdirectory(integration)
