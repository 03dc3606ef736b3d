ibvs_add_benchmark(bench_empc SOURCES bench_empc.cpp LIBS ibvs_empc)
