# noisevo_io: files (KITTI calib/poses, matches CSV, sequence folders) and scenario YAML. Outside the core libraries.
# The default scenario is compiled in, so the main job runs with no file at hand.
file(READ ${PROJECT_SOURCE_DIR}/scenarios/kitti_like.yaml NOISEVO_DEFAULT_SCENARIO)
configure_file(io/embedded_scenario.cc.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenario.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/kitti_like.yaml)

add_library(noisevo_io
  io/atomic_file.cc
  io/csv_columns.cc
  io/kitti_files.cc
  io/matches_csv.cc
  io/points_csv.cc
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
add_library(noisevo_cli STATIC command_flags.cc estimator_flags.cc progress.cc cmd_image_stats.cc cmd_render.cc sweep_file.cc sweep_run.cc sweep_tables.cc cmd_simulate.cc cmd_estimate.cc cmd_options.cc
                               cmd_vo.cc cmd_evaluate.cc cmd_sweep.cc cmd_frontend.cc
                               cmd_euroc_stats.cc cmd_fit_noise.cc cmd_twin.cc
                               ${CMAKE_CURRENT_BINARY_DIR}/embedded_sweep.cc)
target_link_libraries(noisevo_cli PUBLIC noisevo_io noisevo_frontend CLI11::CLI11 Threads::Threads
                                  PRIVATE Boost::headers noisevo_warnings)
target_compile_definitions(noisevo_cli PUBLIC NOISEVO_VERSION="${PROJECT_VERSION}"
                                       PRIVATE NOISEVO_SHARED_DATA="${NOISEVO_SHARED_DATA}")
add_executable(noisevo noisevo_main.cc)
target_link_libraries(noisevo PRIVATE noisevo_cli noisevo_warnings)
target_compile_definitions(noisevo PRIVATE NOISEVO_SHARED_DATA="${NOISEVO_SHARED_DATA}")

# noisevo_frontend: dataset readers and the A-KAZE stereo front end; the only library that uses OpenCV.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
add_library(noisevo_frontend frontend/stereo_frontend.cc frontend/kitti_dataset.cc frontend/euroc_dataset.cc
                             frontend/renderer.cc)
target_include_directories(noisevo_frontend SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(noisevo_frontend PUBLIC noisevo_io noisevo_sim ${OpenCV_LIBS} PRIVATE noisevo_warnings)


# The Python module `noisevo` (tools/python, docs/python.md): built with the project when pybind11 is found
# (option NOISEVO_PYTHON, on by default); importable from build/<preset>/python; installed by cmake --install.
option(NOISEVO_PYTHON "build the Python module when pybind11 is found" ON)
if(NOISEVO_PYTHON AND NOT NOISEVO_FUZZ)
  # Debian's interpreter (its numpy and pandas come from the packages setup.sh installs), unless told otherwise.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development QUIET)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND AND Python3_FOUND)
    set_target_properties(noisevo_io noisevo_cli noisevo_frontend PROPERTIES POSITION_INDEPENDENT_CODE ON)
    pybind11_add_module(noisevo_python python/noisevo_module.cc)
    # The package python/noisevo: the extension _noisevo beside the pure-Python files (testing.py), copied at
    # build time.
    set_target_properties(noisevo_python PROPERTIES OUTPUT_NAME _noisevo
                                                    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/noisevo)
    target_link_libraries(noisevo_python PRIVATE noisevo_cli noisevo_warnings)
    file(GLOB NOISEVO_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/package/*.py)
    foreach(f ${NOISEVO_PYTHON_FILES})
      get_filename_component(name ${f} NAME)
      add_custom_command(TARGET noisevo_python POST_BUILD COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f}
                                 ${PROJECT_BINARY_DIR}/python/noisevo/${name})
    endforeach()
    install(TARGETS noisevo_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/noisevo)
    install(FILES ${NOISEVO_PYTHON_FILES} DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/noisevo)
    set(NOISEVO_PYTHON_MODULE_INTERPRETER ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter the module is for")
  endif()
endif()
