# Benchmarks: they measure, they do not test, so none is registered with ctest.
#   build/bin/bench_solve_time --benchmark_repetitions=5   solve time against the station count
#   build/bin/bench_accuracy <csv-folder>                   the seed's 3.5 simulations and the
#                                                           realistic-station comparisons
#   python3 bench/plot_accuracy.py <csv-folder> docs/figures   the PNGs of docs/accuracy.md, speed.md
add_executable(bench_solve_time solve_time_benchmark.cc)
target_compile_features(bench_solve_time PRIVATE cxx_std_17)
target_link_libraries(bench_solve_time PRIVATE eyeloop::calib eyeloop::sim benchmark::benchmark)

add_executable(bench_accuracy accuracy_benchmark.cc)
target_compile_features(bench_accuracy PRIVATE cxx_std_17)
target_link_libraries(bench_accuracy PRIVATE eyeloop::calib eyeloop::sim)
