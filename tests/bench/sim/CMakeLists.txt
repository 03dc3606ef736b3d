ibvs_add_benchmark(bench_sim SOURCES bench_sim.cpp LIBS ibvs_sensing ibvs_plant)
