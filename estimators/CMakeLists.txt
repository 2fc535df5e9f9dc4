# noisevo::geometry: rigid transforms, the rectified stereo rig, deterministic random numbers. Eigen only.
add_library(noisevo_geometry
  geometry/so3.cc
  geometry/rigid3.cc
  geometry/stereo_rig.cc
  geometry/random.cc
  geometry/two_view_point.cc)
add_library(noisevo::geometry ALIAS noisevo_geometry)
set_target_properties(noisevo_geometry PROPERTIES EXPORT_NAME geometry POSITION_INDEPENDENT_CODE ON)
target_include_directories(noisevo_geometry PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/noisevo>)
target_link_libraries(noisevo_geometry PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:noisevo_warnings>)
target_compile_features(noisevo_geometry PUBLIC cxx_std_20)

# noisevo::estimators: minimal solvers, robust initialisers (the noise models), refinement.
file(GLOB NOISEVO_ESTIMATOR_SOURCES CONFIGURE_DEPENDS solvers/*.cc kernels/*.cc robust/*.cc refine/*.cc vo/*.cc options/*.cc)
list(FILTER NOISEVO_ESTIMATOR_SOURCES EXCLUDE REGEX "_test\\.cc$")
add_library(noisevo_estimators ${NOISEVO_ESTIMATOR_SOURCES})
add_library(noisevo::estimators ALIAS noisevo_estimators)
set_target_properties(noisevo_estimators PROPERTIES EXPORT_NAME estimators POSITION_INDEPENDENT_CODE ON)
target_link_libraries(noisevo_estimators PUBLIC noisevo_geometry Ceres::ceres PRIVATE $<BUILD_INTERFACE:noisevo_warnings>)
