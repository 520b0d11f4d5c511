# tests for core/baselines
