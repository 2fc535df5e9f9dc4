find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per module; every TEST is registered with CTest on its own.
function(noisevo_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main noisevo_warnings)
  target_compile_definitions(${name} PRIVATE NOISEVO_SHARED_DATA="${NOISEVO_SHARED_DATA}"
                                             NOISEVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # A GTEST_SKIP (no ../shared/data) shows as skipped in CTest, not as passed.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

noisevo_test(geometry_test SOURCES geometry_test.cc LIBS noisevo::geometry)
noisevo_test(sim_test SOURCES sim_test.cc LIBS noisevo::sim)
noisevo_test(tracks_test SOURCES tracks_test.cc LIBS noisevo::sim)
noisevo_test(io_test SOURCES io_test.cc LIBS noisevo_io)

# The command line as a user meets it: exit codes, error lines, and the sequence folder checked by an outside script
# that knows only CONVENTIONS.md.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:noisevo> ${PROJECT_SOURCE_DIR}
                               ${Python3_EXECUTABLE})
set_tests_properties(cli_test PROPERTIES TIMEOUT 600)
# Edge inputs that once gave silent wrong answers or unclear errors: failed estimates or exit 2 naming the input.
add_test(NAME edge_inputs_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/edge_inputs_test.sh $<TARGET_FILE:noisevo>
                                      ${PROJECT_SOURCE_DIR} /usr/bin/python3)
set_tests_properties(edge_inputs_test PROPERTIES TIMEOUT 600)
# The real KITTI images of ../shared/data: skipped (exit 77) without it, failed when it is there but incomplete or in CI.
add_test(NAME cli_real_images_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_real_images_test.sh $<TARGET_FILE:noisevo>
                                           ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
set_tests_properties(cli_real_images_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# noisevo twin: the twin of a simulated sequence, and of real KITTI 06 frames 0-6 (that half skipped without ../shared/data).
add_test(NAME twin_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/twin_test.sh $<TARGET_FILE:noisevo> ${PROJECT_SOURCE_DIR}
                                    ${Python3_EXECUTABLE})
set_tests_properties(twin_cli_test PROPERTIES TIMEOUT 600)
# The ground truth's own error against a known answer: KITTI 06's truth perturbed by a seeded 10 mm, 0.02 deg a pair.
add_test(NAME truth_error_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/truth_error_cli_test.sh $<TARGET_FILE:noisevo>
                                          ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
set_tests_properties(truth_error_cli_test PROPERTIES TIMEOUT 900 LABELS long)

# Another CMake project finds the installed noisevo and links noisevo::estimators.
add_test(NAME find_package_consumer_test
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DGENERATOR=${CMAKE_GENERATOR}
                 -DCONSUMER_FLAGS=$<$<BOOL:${NOISEVO_SANITIZE}>:-fsanitize=address,undefined,float-cast-overflow>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(find_package_consumer_test PROPERTIES TIMEOUT 900)

noisevo_test(solvers_test SOURCES solvers_test.cc LIBS noisevo::estimators)
noisevo_test(robust_test SOURCES robust_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(refine_test SOURCES refine_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(bundle_noise_test SOURCES bundle_noise_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(refine_backends_test SOURCES refine_backends_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(window_bundle_test SOURCES window_bundle_test.cc LIBS noisevo::estimators)
noisevo_test(sliding_window_test SOURCES sliding_window_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(magsac_test SOURCES magsac_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(local_optimisation_test SOURCES local_optimisation_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(stopping_rule_test SOURCES stopping_rule_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(prosac_sprt_test SOURCES prosac_sprt_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(early_exit_test SOURCES early_exit_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(residual_noise_test SOURCES residual_noise_test.cc LIBS noisevo::eval)
noisevo_test(scorer_formulas_test SOURCES scorer_formulas_test.cc LIBS noisevo::estimators)
noisevo_test(options_test SOURCES options_test.cc LIBS noisevo::estimators)
# The estimator folders include only the folders below them (no cycle; docs/development.md#layout).
add_test(NAME layering_test COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.py ${PROJECT_SOURCE_DIR})
# Every shipped configuration's name parses back (ParseConfigurationName): the sweeps' and the twin's.
noisevo_test(sweep_names_test SOURCES sweep_names_test.cc LIBS noisevo_cli)
noisevo_test(losses_test SOURCES losses_test.cc LIBS noisevo::estimators)
noisevo_test(hypothesise_and_test_test SOURCES hypothesise_and_test_test.cc LIBS noisevo::estimators noisevo::sim)
noisevo_test(testing_kit_test SOURCES testing_kit_test.cc LIBS noisevo::testing)
# The Python module (tools/python), when built: pytest on known answers, the CLI's numbers and the errors.
if(TARGET noisevo_python)
  add_test(NAME python_test COMMAND ${NOISEVO_PYTHON_MODULE_INTERPRETER} -m pytest -q -p no:cacheprovider
                                    ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_test PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;NOISEVO_BIN=$<TARGET_FILE:noisevo>;NOISEVO_SOURCE=${PROJECT_SOURCE_DIR};NOISEVO_SHARED_DATA=${NOISEVO_SHARED_DATA}")
endif()
noisevo_test(eval_test SOURCES eval_test.cc LIBS noisevo::eval)
noisevo_test(noise_fit_test SOURCES noise_fit_test.cc LIBS noisevo::eval)
noisevo_test(twin_test SOURCES twin_test.cc LIBS noisevo::eval)
noisevo_test(truth_error_test SOURCES truth_error_test.cc LIBS noisevo::eval)
noisevo_test(calibration_fit_test SOURCES calibration_fit_test.cc LIBS noisevo::eval)
noisevo_test(twin_library_test SOURCES twin_library_test.cc LIBS noisevo::eval)
add_test(NAME sweep_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:noisevo> ${PROJECT_SOURCE_DIR}
                                 ${Python3_EXECUTABLE})
set_tests_properties(sweep_test PROPERTIES TIMEOUT 900)
# A real one-node Slurm cluster (run as root; slurm-wlm and munge from scripts/setup.sh): job array + merge.
add_test(NAME slurm_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:noisevo> ${PROJECT_SOURCE_DIR}
                                 ${Python3_EXECUTABLE})
set_tests_properties(slurm_test PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS long)
add_test(NAME plot_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.sh $<TARGET_FILE:noisevo> ${PROJECT_SOURCE_DIR})
set_tests_properties(plot_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# The study on the real KITTI sequences (tools/real_study.py), quick run on frames 0..10 of 06, and the two-view
# residual it uses against exact data.
add_test(NAME real_study_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/real_study_test.sh $<TARGET_FILE:noisevo>
                                      ${PROJECT_SOURCE_DIR})
set_tests_properties(real_study_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
noisevo_test(frontend_test SOURCES frontend_test.cc LIBS noisevo_frontend)
# New Tsukuba's track and disparity-map conventions, decided photometrically on ../shared/data (no features).
noisevo_test(tsukuba_convention_test SOURCES tsukuba_convention_test.cc LIBS noisevo_frontend)
# Feature tracks on real images: the front end's against tests/reference/opencv_tracks.py on KITTI 07, the window on 06's.
add_test(NAME tracks_real_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tracks_real_test.sh $<TARGET_FILE:noisevo>
                                       ${PROJECT_SOURCE_DIR})
set_tests_properties(tracks_real_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 LABELS long)

# The paper's study, quick variant: the claims that must hold on synthetic data with exact truth (tools/reproduce.py
# exits 1 when one does not). Needs Debian's python3 with matplotlib (scripts/setup.sh installs it).
add_test(NAME reproduce_quick_test
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/reproduce.py --noisevo $<TARGET_FILE:noisevo>
                 --out ${CMAKE_CURRENT_BINARY_DIR}/reproduce_quick --quick)
set_tests_properties(reproduce_quick_test PROPERTIES TIMEOUT 1200 LABELS long)
