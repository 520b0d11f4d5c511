# tests for core/hierarchy
