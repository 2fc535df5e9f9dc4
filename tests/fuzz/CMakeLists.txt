# libFuzzer harnesses (option NOISEVO_FUZZ, preset `fuzz`; Debian's clang). Every noisevo source of this build is
# compiled with -fsanitize=address,undefined,float-cast-overflow and libFuzzer's coverage; each harness links
# -fsanitize=fuzzer. scripts/fuzz.sh [SECONDS] runs them; CI runs each for a short, bounded time.
set(NOISEVO_FUZZ_HARNESSES scenario_yaml sweep_yaml matches_csv kitti_files tsukuba_track estimators noise_csv
                            euroc_sensor points_csv)
set(fuzz_libs_scenario_yaml noisevo_io)
set(fuzz_libs_sweep_yaml noisevo_cli)
set(fuzz_libs_matches_csv noisevo_io)
set(fuzz_libs_kitti_files noisevo_io)
set(fuzz_libs_tsukuba_track noisevo_frontend)
set(fuzz_libs_estimators noisevo_estimators noisevo_sim)
set(fuzz_libs_noise_csv noisevo_io)
set(fuzz_libs_euroc_sensor noisevo_frontend)
set(fuzz_libs_points_csv noisevo_io)
foreach(h IN LISTS NOISEVO_FUZZ_HARNESSES)
  add_executable(fuzz_${h} fuzz_${h}.cc)
  target_link_libraries(fuzz_${h} PRIVATE ${fuzz_libs_${h}})
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
endforeach()
