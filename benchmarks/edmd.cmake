# EDMD benchmarks (included from benchmarks/CMakeLists.txt); one line per benchmark.
granular_add_benchmark(bench_prediction SOURCES bench_prediction.cpp LIBS granular_core Boost::headers)
granular_add_benchmark(bench_edmd SOURCES bench_edmd.cpp LIBS granular_edmd)
