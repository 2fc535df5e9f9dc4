# Google Benchmark programs (option NOISEVO_BUILD_BENCHMARKS). Run: build/bench/tests/bench/noisevo_bench
find_package(benchmark REQUIRED)
add_executable(noisevo_bench sim_bench.cc)
target_link_libraries(noisevo_bench PRIVATE noisevo::sim noisevo::estimators benchmark::benchmark benchmark::benchmark_main
                                            noisevo_warnings)
