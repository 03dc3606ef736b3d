ibvs_add_benchmark(bench_nmpc SOURCES bench_nmpc.cpp LIBS ibvs_nmpc)
