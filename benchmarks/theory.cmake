# Benchmarks for theory/ (included by benchmarks/CMakeLists.txt).
granular_add_benchmark(bench_theory
  SOURCES bench_theory.cpp
  LIBS granular_theory)
