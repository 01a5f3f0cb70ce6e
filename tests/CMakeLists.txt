# GoogleTest suites mirroring libsim/ and libmodel/. Fast tests run by default;
# long physics checks carry the label `validation` (ctest -L validation).
include(GoogleTest)

function(lfo_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main lfo_warnings)
  target_compile_definitions(${name} PRIVATE LFO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LFO_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(T_LABELS)
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

lfo_add_test(test_sim_config SOURCES sim/test_config.cpp LIBS lfo::sim)
lfo_add_test(test_sim_drive SOURCES sim/test_drive.cpp LIBS lfo::sim)
lfo_add_test(test_sim_lattice SOURCES sim/test_lattice.cpp LIBS lfo::sim)
lfo_add_test(test_model_models SOURCES model/test_models.cpp LIBS lfo::model)
lfo_add_test(test_model_spectrum SOURCES model/test_spectrum.cpp LIBS lfo::model)
lfo_add_test(test_model_ensemble SOURCES model/test_ensemble.cpp LIBS lfo::model)
lfo_add_test(test_model_welch SOURCES model/test_welch.cpp LIBS lfo::model GSL::gsl)
lfo_add_test(test_model_phase SOURCES model/test_phase.cpp LIBS lfo::model)
lfo_add_test(test_model_ode SOURCES model/test_ode.cpp LIBS lfo::model Boost::headers)
lfo_add_test(test_model_hydro SOURCES model/test_hydro.cpp LIBS lfo::model)
lfo_add_test(test_model_forcing SOURCES model/test_forcing.cpp LIBS lfo::model)
lfo_add_test(test_run SOURCES run/test_run.cpp LIBS lfo::run)
lfo_add_test(test_fuzz SOURCES fuzz/test_fuzz.cpp LIBS lfo::run)

# The command-line tools: exit codes and one-line errors.
if(LFO_BUILD_TOOLS)
  add_test(NAME cli.check_default COMMAND lfo-sim check)
  add_test(NAME cli.check_column COMMAND lfo-sim check ${PROJECT_SOURCE_DIR}/data/configs/column.toml --json)
  add_test(NAME cli.check_unknown_key COMMAND lfo-sim check --set drive.amplitde=2)
  set_tests_properties(cli.check_unknown_key PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli.kill_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill_resume.sh $<TARGET_FILE:lfo-sim>
           ${CMAKE_CURRENT_BINARY_DIR}/kill_resume_work)
  set_tests_properties(cli.kill_resume PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  add_test(NAME cli.signal_latency COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/signal_latency.sh $<TARGET_FILE:lfo-sim>
           ${CMAKE_CURRENT_BINARY_DIR}/signal_latency_work)
  set_tests_properties(cli.signal_latency PROPERTIES TIMEOUT 60)
  add_test(NAME cli.writers_ensemble COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/writers_ensemble.sh $<TARGET_FILE:lfo-sim>
           ${CMAKE_CURRENT_BINARY_DIR}/writers_ensemble_work)
  set_tests_properties(cli.writers_ensemble PROPERTIES TIMEOUT 120)
  add_test(NAME cli.full_disk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/full_disk.sh $<TARGET_FILE:lfo-sim>
           ${CMAKE_CURRENT_BINARY_DIR}/full_disk_work)
  set_tests_properties(cli.full_disk PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  add_test(NAME cli.empty_names COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/empty_names.sh $<TARGET_FILE:lfo-sim>
           ${CMAKE_CURRENT_BINARY_DIR}/empty_names_work)
  add_test(NAME cli.run_h5_integrity COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_h5_integrity.sh $<TARGET_FILE:lfo-sim>
           $<TARGET_FILE:lfo-model> ${CMAKE_CURRENT_BINARY_DIR}/run_h5_integrity_work)
  add_test(NAME cli.sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep.sh $<TARGET_FILE:lfo-sim> $<TARGET_FILE:lfo-model>
           ${CMAKE_CURRENT_BINARY_DIR}/sweep_work)
  set_tests_properties(cli.sweep PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  add_test(NAME cli.sweep_shard COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_shard.sh $<TARGET_FILE:lfo-sim>
           ${CMAKE_CURRENT_BINARY_DIR}/sweep_shard_work)
  set_tests_properties(cli.sweep_shard PROPERTIES TIMEOUT 120)
  add_test(NAME cli.sweep_dynamic COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_dynamic.sh $<TARGET_FILE:lfo-sim>
           ${CMAKE_CURRENT_BINARY_DIR}/sweep_dynamic_work)
  set_tests_properties(cli.sweep_dynamic PROPERTIES TIMEOUT 240)
  add_test(NAME cli.hostile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile.sh $<TARGET_FILE:lfo-sim> $<TARGET_FILE:lfo-model>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile_work)
  # ASan+UBSan (issue #25 item 9): a sanitizer build of its own and the suites and CLI scripts
  # that restore, forge, fuzz and resume through it; ≈ 10 min on 2 cores, so a label of its own
  # (not in the README's quick test command; .ci/run runs it after that: ctest -L sanitize).
  if(NOT LFO_SANITIZE)
    add_test(NAME sanitize.asan_ubsan COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sanitize/asan.sh ${PROJECT_SOURCE_DIR}
             ${CMAKE_CURRENT_BINARY_DIR}/sanitize_work)
    set_tests_properties(sanitize.asan_ubsan PROPERTIES LABELS sanitize TIMEOUT 2400 RUN_SERIAL TRUE)
  endif()
  add_test(NAME cli.slurm_dry_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/slurm_dry_run.sh $<TARGET_FILE:lfo-sim>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_dry_run_work)
  # A real single-node SLURM (issue #24 item 5): installs slurmctld/slurmd/munge if missing, starts
  # and stops its own daemons; exit 77 (skipped) where they cannot be installed or started.
  add_test(NAME slurm.cluster COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/cluster.sh $<TARGET_FILE:lfo-sim> $<TARGET_FILE:lfo-model>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_work)
  set_tests_properties(slurm.cluster PROPERTIES LABELS slurm TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  add_test(NAME cli.walk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/walk.sh $<TARGET_FILE:lfo-sim> ${CMAKE_CURRENT_BINARY_DIR}/walk_work)
  set_tests_properties(cli.walk PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  add_test(NAME cli.phase COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/phase.sh $<TARGET_FILE:lfo-sim> $<TARGET_FILE:lfo-model>
           ${CMAKE_CURRENT_BINARY_DIR}/phase_work)
  set_tests_properties(cli.phase PROPERTIES TIMEOUT 180)
  add_test(NAME cli.figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/figures.sh $<TARGET_FILE:lfo-sim> $<TARGET_FILE:lfo-model>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/figures_work)
  set_tests_properties(cli.figures PROPERTIES TIMEOUT 180)
  add_test(NAME cli.reproduce COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/reproduce.sh $<TARGET_FILE:lfo-sim> $<TARGET_FILE:lfo-model>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/reproduce_work)
  set_tests_properties(cli.reproduce PROPERTIES TIMEOUT 400)
  add_test(NAME cli.model COMMAND ${CMAKE_COMMAND} -DMODEL=$<TARGET_FILE:lfo-model> -DSIM=$<TARGET_FILE:lfo-sim>
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/model_cli_work -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/model_cli.cmake)
  add_test(NAME cli.exit_codes COMMAND ${CMAKE_COMMAND} -DLFO_SIM=$<TARGET_FILE:lfo-sim>
           -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_work
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/exit_codes.cmake)
endif()

add_test(NAME layers.include_graph COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layers.cmake)

# import lfo (python/): each binding against the tools to the bit, its errors, Ctrl-C and resume,
# and the module from an install prefix.
if(LFO_PYTHON_BUILT AND LFO_BUILD_TOOLS)
  add_test(NAME python.lfo COMMAND ${LFO_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.lfo PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LFO_SIM=$<TARGET_FILE:lfo-sim>;LFO_MODEL=$<TARGET_FILE:lfo-model>;LFO_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
endif()

# cmake --install gives a package that an outside project finds with find_package(lfo).
# (Not in a sanitizer build: the example would need the sanitizers' link flags too.)
if(NOT LFO_SANITIZE)
set(_lfo_py_args "")
if(LFO_PYTHON_BUILT)
  set(_lfo_py_args -DPYTHON=${LFO_PYTHON_EXECUTABLE} -DPYDIR=${LFO_PYTHON_INSTALL_DIR})
endif()
add_test(NAME install.find_package COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
         -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_work ${_lfo_py_args}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/install/consume.cmake)
set_tests_properties(install.find_package PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()

lfo_add_test(test_sim_calendar SOURCES sim/test_calendar.cpp LIBS lfo::sim)
lfo_add_test(test_sim_predict SOURCES sim/test_predict.cpp LIBS lfo::sim)
lfo_add_test(test_sim_collide SOURCES sim/test_collide.cpp LIBS lfo::sim)
lfo_add_test(test_sim_cell_grid SOURCES sim/test_cell_grid.cpp LIBS lfo::sim)
lfo_add_test(test_sim_engine SOURCES sim/test_engine.cpp LIBS lfo::sim)
lfo_add_test(test_sim_observe SOURCES sim/test_observe.cpp LIBS lfo::sim HDF5::HDF5)
lfo_add_test(test_sim_forged_state SOURCES sim/test_forged_state.cpp LIBS lfo::sim)
lfo_add_test(test_sim_riding SOURCES sim/test_riding.cpp LIBS lfo::sim)

# Long physics validations (validation.md T4–T11): ctest -L validation; docs/validation.md.
lfo_add_test(test_validation_bulk SOURCES validation/test_bulk.cpp LIBS lfo::sim LABELS validation)
lfo_add_test(test_validation_ball SOURCES validation/test_ball.cpp LIBS lfo::sim LABELS validation)
lfo_add_test(test_validation_barometric SOURCES validation/test_barometric.cpp LIBS lfo::sim LABELS validation)
lfo_add_test(test_validation_invariants SOURCES validation/test_invariants.cpp LIBS lfo::sim LABELS validation)
lfo_add_test(test_validation_dilute_gas SOURCES validation/test_dilute_gas.cpp LIBS lfo::sim LABELS validation)
lfo_add_test(test_validation_bed SOURCES validation/test_bed.cpp LIBS lfo::sim LABELS validation)
if(LFO_BUILD_TOOLS)
  add_test(NAME validation.phase_states COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validation/phase_states.sh $<TARGET_FILE:lfo-sim>
           $<TARGET_FILE:lfo-model> ${CMAKE_CURRENT_BINARY_DIR}/phase_states_work)
  set_tests_properties(validation.phase_states PROPERTIES LABELS validation TIMEOUT 600)
  add_test(NAME validation.hydro_column COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validation/hydro_column.sh $<TARGET_FILE:lfo-sim>
           $<TARGET_FILE:lfo-model> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hydro_column_work)
  set_tests_properties(validation.hydro_column PROPERTIES LABELS validation TIMEOUT 600)
endif()
lfo_add_test(test_sim_run_file_fuzz SOURCES sim/test_run_file_fuzz.cpp LIBS lfo::sim lfo::model)
