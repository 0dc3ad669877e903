# tests for robot_agent
