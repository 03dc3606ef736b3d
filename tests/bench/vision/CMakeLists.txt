ibvs_add_benchmark(bench_vision SOURCES bench_vision.cpp LIBS ibvs_vision)
