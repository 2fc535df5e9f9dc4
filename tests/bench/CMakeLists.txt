# Google Benchmark programs (option NOISEVO_BUILD_BENCHMARKS). Run with the bench preset:
#   cmake --preset bench && cmake --build --preset bench && build/bench/tests/bench/noisevo_bench
# OpenCV appears here only for the solvePnPRansac comparison.
find_package(benchmark REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
add_executable(noisevo_bench sim_bench.cc robust_bench.cc refine_bench.cc frontend_bench.cc)
target_link_libraries(noisevo_bench PRIVATE noisevo::sim noisevo::estimators ${OpenCV_LIBS} benchmark::benchmark
                                            benchmark::benchmark_main noisevo_warnings)
target_include_directories(noisevo_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(noisevo_bench PRIVATE noisevo_frontend)
target_compile_definitions(noisevo_bench PRIVATE NOISEVO_SHARED_DATA="${NOISEVO_SHARED_DATA}")
