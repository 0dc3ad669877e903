# tests for scenario
