# noisevo::sim: rigs, trajectories, scenes, inlier noise, outliers, calibration bias. Uses the geometry library only.
add_library(noisevo_sim scenario.cc true_camera.cc trajectory.cc simulator.cc)
add_library(noisevo::sim ALIAS noisevo_sim)
set_target_properties(noisevo_sim PROPERTIES EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON)
target_link_libraries(noisevo_sim PUBLIC noisevo_geometry PRIVATE $<BUILD_INTERFACE:noisevo_warnings>)
