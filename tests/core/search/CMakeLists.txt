# tests for core/search
