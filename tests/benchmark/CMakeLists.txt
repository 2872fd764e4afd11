# The imitation benchmark's combinations and tables (no imitation runs).
spatialrel_add_test(imitation_benchmark_test imitation_benchmark_test.cpp)
