# tests for core/mesh
