# Google Benchmark programs (option NOISEVO_BUILD_BENCHMARKS). Run with the bench preset:
#   cmake --preset bench && cmake --build --preset bench && build/bench/tests/bench/noisevo_bench
# OpenCV appears here only for the solvePnPRansac comparison, OpenGV for its absolute-pose RANSAC.
find_package(benchmark REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
add_executable(noisevo_bench sim_bench.cc robust_bench.cc refine_bench.cc frontend_bench.cc)
target_link_libraries(noisevo_bench PRIVATE noisevo::sim noisevo::estimators ${OpenCV_LIBS} benchmark::benchmark
                                            benchmark::benchmark_main noisevo_warnings)
target_include_directories(noisevo_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(noisevo_bench PRIVATE noisevo_frontend)
target_compile_definitions(noisevo_bench PRIVATE NOISEVO_SHARED_DATA="${NOISEVO_SHARED_DATA}")
# OpenGV (Debian libopengv-dev, installed by scripts/setup.sh): the second peer beside OpenCV.
find_package(opengv QUIET)
if(opengv_FOUND)
  target_link_libraries(noisevo_bench PRIVATE opengv)
  target_compile_definitions(noisevo_bench PRIVATE NOISEVO_HAVE_OPENGV=1)
else()
  message(STATUS "OpenGV not found: the benchmark binary runs without its OpenGV peer")
endif()

# The steady-state allocation count (issue 38): a binary of its own, because it replaces malloc to count.
add_executable(noisevo_alloc_bench allocation_bench.cc)
target_link_libraries(noisevo_alloc_bench PRIVATE noisevo::sim noisevo::estimators benchmark::benchmark
                                                  benchmark::benchmark_main noisevo_warnings)

# CI runs every benchmark once, with a minimal time, so that one that crashes or gives a wrong answer fails.
if(NOISEVO_BUILD_TESTS)
  add_test(NAME bench_smoke_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_bench.py
                                         $<TARGET_FILE:noisevo_bench>)
  set_tests_properties(bench_smoke_test PROPERTIES TIMEOUT 600 ENVIRONMENT "NOISEVO_SHARED_DATA=${NOISEVO_SHARED_DATA}")
  add_test(NAME alloc_bench_smoke_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_bench.py
                                               $<TARGET_FILE:noisevo_alloc_bench>)
  set_tests_properties(alloc_bench_smoke_test PROPERTIES TIMEOUT 600)
endif()
