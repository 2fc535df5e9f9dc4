# noisevo::sim: rigs, trajectories, scenes, inlier noise, outliers, calibration bias. Uses the geometry library only.
add_library(noisevo_sim scenario.cc inlier_noise.cc true_camera.cc trajectory.cc simulator.cc calibration_error.cc)
add_library(noisevo::sim ALIAS noisevo_sim)
set_target_properties(noisevo_sim PROPERTIES EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON)
target_link_libraries(noisevo_sim PUBLIC noisevo_geometry PRIVATE $<BUILD_INTERFACE:noisevo_warnings>)

# noisevo::eval: metrics against exact truth (per pair, KITTI odometry, ATE/RPE, Cramer-Rao bound).
add_library(noisevo_eval eval/kitti_metric.cc eval/trajectory_metrics.cc eval/pair_metrics.cc eval/noise_fit.cc eval/twin_fit.cc eval/statistics.cc
            eval/truth_error.cc
            eval/calibration_fit.cc eval/monte_carlo.cc eval/twin/twin.cc)
add_library(noisevo::eval ALIAS noisevo_eval)
set_target_properties(noisevo_eval PROPERTIES EXPORT_NAME eval POSITION_INDEPENDENT_CODE ON)
target_link_libraries(noisevo_eval PUBLIC noisevo_sim noisevo_estimators PRIVATE $<BUILD_INTERFACE:noisevo_warnings>)

# noisevo::testing: known-answer cases, GoogleTest matchers and statistical checks for any estimator
# (sim/testing/known_answers.h). Built when GoogleTest is found; exported by find_package(noisevo).
find_package(GTest QUIET)
if(GTest_FOUND)
  add_library(noisevo_testing testing/known_answers.cc)
  add_library(noisevo::testing ALIAS noisevo_testing)
  set_target_properties(noisevo_testing PROPERTIES EXPORT_NAME testing POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(noisevo_testing PUBLIC noisevo_eval GTest::gtest GTest::gmock
                                        PRIVATE $<BUILD_INTERFACE:noisevo_warnings>)
endif()
