# tests for world
