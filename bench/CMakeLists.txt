# Benchmarks: they measure, they do not test, so none is registered with ctest.
#   build/bin/bench_solve_time --benchmark_repetitions=5   solve time against the station count
#   build/bin/bench_accuracy <csv-folder>                   RR-3507's 3.5 simulations and the
#                                                           realistic-station comparisons
#   python3 bench/plot_accuracy.py <csv-folder> docs/benchmarks/figures   the PNGs of docs/benchmarks/accuracy.md, speed.md
#   taskset -c 1 build/bin/bench_loop_latency --json=loop.json   the servo loop's latency (image in
#                                                           the node's handler to command
#                                                           published), its breakdown, TargetCamera's
#                                                           render time, and the loop on three
#                                                           boards (docs/benchmarks/servo_loop.md)
add_executable(bench_solve_time solve_time_benchmark.cc)
target_compile_features(bench_solve_time PRIVATE cxx_std_17)
target_link_libraries(bench_solve_time PRIVATE eyeloop::calib eyeloop::peers eyeloop::sim benchmark::benchmark)

add_executable(bench_accuracy accuracy_benchmark.cc)
target_compile_features(bench_accuracy PRIVATE cxx_std_17)
target_link_libraries(bench_accuracy PRIVATE eyeloop::calib eyeloop::peers eyeloop::sim)

# A plain main, not Google Benchmark: it reports medians and p99 of per-image latencies, which
# Google Benchmark's per-iteration means do not give.
add_executable(bench_loop_latency loop_latency_benchmark.cc)
target_compile_features(bench_loop_latency PRIVATE cxx_std_17)
target_include_directories(bench_loop_latency PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_loop_latency PRIVATE eyeloop::servo eyeloop::sim eyeloop::vision
  visp_core visp_vision visp_detection nlohmann_json::nlohmann_json opencv_core opencv_aruco)

# build/bin/bench_online_update   AddMotion, Solve, AddStation of the online hand-eye updater
add_executable(bench_online_update online_update_benchmark.cc)
target_compile_features(bench_online_update PRIVATE cxx_std_17)
target_link_libraries(bench_online_update PRIVATE eyeloop::calib eyeloop::io eyeloop::sim benchmark::benchmark)

# build/bin/bench_autocalibration [trials] [csv]   target-free calibration's accuracy against the
#                                                  truth (docs/benchmarks/autocalibration.md)
# build/bin/bench_autocalibration --adverse [seeds] [csv]   its claims on the adverse scenes
#                                                  (feature-poor, chessboard, one axis, small
#                                                  motions, broken chain): claimed but wrong
add_executable(bench_autocalibration autocalibration_benchmark.cc)
target_compile_features(bench_autocalibration PRIVATE cxx_std_17)
target_link_libraries(bench_autocalibration PRIVATE eyeloop::autocalib eyeloop::calib eyeloop::sim)

# build/bin/bench_affine_models   the affine camera models' error against perspective at the
#                                 autocalibration demo's geometry and farther (docs/benchmarks/autocalibration.md)
add_executable(bench_affine_models affine_models_benchmark.cc)
target_compile_features(bench_affine_models PRIVATE cxx_std_17)
target_link_libraries(bench_affine_models PRIVATE eyeloop::projection eyeloop::sim)

# build/bin/bench_lcm_flood [--rate HZ] [--seconds S]   malformed messages on every channel, for
#                                                       the soak test (scripts/soak)
add_executable(bench_lcm_flood lcm_flood.cc)
target_compile_features(bench_lcm_flood PRIVATE cxx_std_17)
target_link_libraries(bench_lcm_flood PRIVATE eyeloop::messages)

# build/bin/bench_online_knocks --out knocks.csv   online recalibration against a knock at any
#                                                  moment, and false alarms without knocks
#                                                  (docs/online_recalibration.md)
add_executable(bench_online_knocks online_knocks_benchmark.cc)
target_compile_features(bench_online_knocks PRIVATE cxx_std_17)
target_link_libraries(bench_online_knocks PRIVATE eyeloop::app)

# build/bin/bench_chessboard_detectors [poses]   OpenCV's classic and sector-based chessboard
#                                                detectors by blur and noise (docs/reference/targets.md)
add_executable(bench_chessboard_detectors chessboard_detectors_benchmark.cc)
target_compile_features(bench_chessboard_detectors PRIVATE cxx_std_17)
target_include_directories(bench_chessboard_detectors PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_chessboard_detectors PRIVATE eyeloop::sim eyeloop::vision opencv_core opencv_imgproc
  opencv_calib3d)
