# noisevo_io: files (KITTI calib/poses, matches CSV, sequence folders) and scenario YAML. Outside the core libraries.
# The default scenario is compiled in, so the main job runs with no file at hand.
file(READ ${PROJECT_SOURCE_DIR}/scenarios/kitti_like.yaml NOISEVO_DEFAULT_SCENARIO)
configure_file(io/embedded_scenario.cc.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenario.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/kitti_like.yaml)

add_library(noisevo_io
  io/atomic_file.cc
  io/kitti_files.cc
  io/matches_csv.cc
  io/scenario_yaml.cc
  io/sequence_folder.cc
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenario.cc)
target_link_libraries(noisevo_io PUBLIC noisevo_eval noisevo_sim noisevo_estimators yaml-cpp nlohmann_json::nlohmann_json
                                 PRIVATE noisevo_warnings)

file(READ ${PROJECT_SOURCE_DIR}/scenarios/sweeps/demo.yaml NOISEVO_DEMO_SWEEP)
configure_file(embedded_sweep.cc.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_sweep.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/sweeps/demo.yaml)
# noisevo_cli: the subcommands (everything of the program but main), so the fuzz harnesses can call the sweep
# parser. Not installed.
add_library(noisevo_cli STATIC progress.cc sweep_file.cc sweep_run.cc sweep_tables.cc cmd_simulate.cc cmd_estimate.cc
                               cmd_vo.cc cmd_evaluate.cc cmd_sweep.cc cmd_frontend.cc
                               ${CMAKE_CURRENT_BINARY_DIR}/embedded_sweep.cc)
target_link_libraries(noisevo_cli PUBLIC noisevo_io noisevo_frontend CLI11::CLI11 Threads::Threads
                                  PRIVATE Boost::headers noisevo_warnings)
target_compile_definitions(noisevo_cli PUBLIC NOISEVO_VERSION="${PROJECT_VERSION}"
                                       PRIVATE NOISEVO_SHARED_DATA="${NOISEVO_SHARED_DATA}")
add_executable(noisevo noisevo_main.cc)
target_link_libraries(noisevo PRIVATE noisevo_cli noisevo_warnings)
target_compile_definitions(noisevo PRIVATE NOISEVO_SHARED_DATA="${NOISEVO_SHARED_DATA}")

# noisevo_frontend: dataset readers and the A-KAZE stereo front end; the only library that uses OpenCV.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d)
add_library(noisevo_frontend frontend/stereo_frontend.cc frontend/kitti_dataset.cc frontend/renderer.cc)
target_include_directories(noisevo_frontend SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(noisevo_frontend PUBLIC noisevo_io noisevo_sim ${OpenCV_LIBS} PRIVATE noisevo_warnings)

