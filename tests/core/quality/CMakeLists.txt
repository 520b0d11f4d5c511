# tests for core/quality
