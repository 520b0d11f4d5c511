# Benchmarks print numbers; they are never timed tests. See bench/README.md for figures.
