# lfo-model's exit codes and one-line errors, and its output on a real run folder.
include(${CMAKE_CURRENT_LIST_DIR}/expect.cmake)
macro(expect_exit expected_rc needle)
  expect_command(${expected_rc} "${needle}" FALSE ${ARGN})
endmacro()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/bad)
expect_exit(2 "no such run folder" ${MODEL} fit ${WORK}/missing)
expect_exit(2 "run.h5: missing" ${MODEL} fit ${WORK}/bad)
file(WRITE ${WORK}/bad/run.h5 "not hdf5")
expect_exit(2 "not an HDF5 file" ${MODEL} fit ${WORK}/bad)
expect_exit(2 "missing --m-s" ${MODEL} predict --rho-g 0.3 --h-g 10)
expect_exit(2 "lfo-model: error:" ${MODEL} predict --rho-g -0.3 --m-s 6 --h-g 10)
expect_exit(2 "lfo-model: error:" ${MODEL} predict --rho-g 0 --m-s 6 --h-g 10)
expect_exit(2 "give both --strength and --amplitude" ${MODEL} predict --rho-g 0.3 --m-s 6 --h-g 10 --strength 400)
# Issue #12.8: NaN and infinite arguments are refused as such (NaN used to read as "missing"), and
# the message is short (CLI11's range check printed DBL_MAX with 309 digits).
expect_exit(2 "--rho-g: allowed a finite number > 0, got 'nan'" ${MODEL} predict --rho-g nan --m-s 6 --h-g 10)
expect_exit(2 "--h-g: allowed a finite number > 0, got 'inf'" ${MODEL} predict --rho-g 0.3 --m-s 6 --h-g inf)
# predict --hydro (issue #22): bad control parameters are one line and exit 2, a state with no
# floating cluster too; the paper's column gives the hydrodynamic keys.
expect_exit(2 "--strength: allowed a finite number > 0" ${MODEL} predict --hydro --amplitude 1 --strength 0)
expect_exit(2 "--strength: allowed a finite number > 0" ${MODEL} predict --hydro --amplitude 1 --strength -4)
expect_exit(2 "--filling: allowed a finite number > 0" ${MODEL} predict --hydro --amplitude 1 --strength 400 --filling 0)
expect_exit(2 "restitution e = 1.2 is out of range (allowed: 0 < e <= 1)" ${MODEL} predict --hydro --amplitude 1 --strength 400 --restitution 1.2)
expect_exit(2 "restitution e = 0 is out of range" ${MODEL} predict --hydro --amplitude 1 --strength 400 --restitution 0)
expect_exit(2 "no floating cluster" ${MODEL} predict --hydro --amplitude 1 --strength 4)
expect_exit(2 "--hydro needs --strength S and --amplitude A" ${MODEL} predict --hydro --strength 400)
expect_exit(2 "--profile ${WORK}/missing/p.csv: no folder" ${MODEL} predict --hydro --amplitude 1 --strength 400 --profile ${WORK}/missing/p.csv)
expect_exit(0 "\"omega0_hydro\"" ${MODEL} predict --hydro --amplitude 1 --strength 400 --json)
expect_exit(0 "\"phi_max_hydro\"" ${MODEL} predict --hydro --amplitude 1 --strength 400 --json)
# predict: ω₀ = sqrt(0.4/6.4) = 0.25 exactly; sqrt(1.67/16.7) = sqrt(0.1).
expect_exit(0 "omega0_continuum = 0.25 rad/t_g" ${MODEL} predict --rho-g 0.4 --m-s 6.4 --h-g 16.7)
# A short three-seed ensemble of the column, fitted as one group.
expect_exit(0 "" ${SIM} run --out ${WORK}/e --seeds 1-3 --jobs 2 --set run.periods=1000 --set run.transient_periods=100 --quiet)
expect_exit(0 "" ${MODEL} fit ${WORK}/e/seed-0001 ${WORK}/e/seed-0002 ${WORK}/e/seed-0003 --json)
string(JSON runs GET "${LAST_OUT}" ensembles 0 runs)
string(JSON w0 GET "${LAST_OUT}" ensembles 0 omega0_fft)
string(JSON wc GET "${LAST_OUT}" ensembles 0 omega0_continuum)
if(NOT runs EQUAL 3)
  message(FATAL_ERROR "the three seeds did not form one ensemble: ${LAST_OUT}")
endif()
# ω₀ of the column at S = 400 lies far below the drive (ω = 20) and above the window's floor.
if(w0 LESS 0.05 OR w0 GREATER 5 OR wc LESS 0.05 OR wc GREATER 5)
  message(FATAL_ERROR "implausible omega0: fft ${w0}, continuum ${wc}")
endif()
if(NOT EXISTS ${WORK}/e/spectrum.csv OR NOT EXISTS ${WORK}/e/spectrum_welch.csv)
  message(FATAL_ERROR "the ensemble's averaged spectra were not written")
endif()
# The Python readers (data/studies/lfo_results.py) read both; the Welch band holds its estimate.
if(EXISTS /usr/bin/python3)
  file(WRITE ${WORK}/readers.py "import sys\nsys.path.insert(0, '${CMAKE_CURRENT_LIST_DIR}/../../data/studies')\n"
       "from lfo_results import read_spectrum, read_welch\n"
       "raw, sm = read_spectrum('${WORK}/e/spectrum.csv')\nw = read_welch('${WORK}/e/spectrum_welch.csv')\n"
       "assert len(raw) > 100 and len(sm) > 10 and len(w['omega']) > 10\n"
       "assert (w['psd_lo'] < w['psd']).all() and (w['psd'] < w['psd_hi']).all() and (w['dof'] > 2).all()\n"
       "print('readers ok')\n")
  expect_exit(0 "readers ok" /usr/bin/python3 ${WORK}/readers.py)
endif()
# Every key of the fitted ω₀ and the diagnostics is in --json (issue #11); errors of the three-run
# ensemble exist (jackknife), those of one run are null, never 0.
expect_exit(0 "" ${MODEL} fit ${WORK}/e/seed-0001 ${WORK}/e/seed-0002 ${WORK}/e/seed-0003 --json --no-spectrum)
foreach(key omega0_fit omega0_fit_error omega0_acf omega0_acf_error tau_acf Q_acf Q_fit omega0_fft_error
        omega0_fft_bin_width fft_fit_disagree gamma_eff m_g_over_m_s h_offset h_cushion omega0_cushion
        omega0_cushion_f40 omega0_cushion_f60 ratio_continuum_fit ratio_thermodynamic_fit ratio_cushion_fit
        ratio_cushion resampling seeds)
  string(JSON type ERROR_VARIABLE err TYPE "${LAST_OUT}" ensembles 0 ${key})
  if(err OR type STREQUAL "NULL")
    message(FATAL_ERROR "lfo-model fit --json lacks ${key} (or it is null) for a three-run ensemble: ${err}")
  endif()
endforeach()
expect_exit(0 "" ${MODEL} fit ${WORK}/e/seed-0001 --json --no-spectrum)
# One shape whatever the runs (issue #23 item 4): an object with the ensembles and the power laws,
# also for one run (no power law: an empty list, not a list of ensembles in place of the object).
string(JSON laws_type TYPE "${LAST_OUT}" power_laws)
string(JSON n_ens LENGTH "${LAST_OUT}" ensembles)
if(NOT laws_type STREQUAL "ARRAY" OR NOT n_ens EQUAL 1)
  message(FATAL_ERROR "lfo-model fit --json of one run is not {ensembles: [1], power_laws: []}: ${LAST_OUT}")
endif()
string(JSON type TYPE "${LAST_OUT}" ensembles 0 omega0_fit_error)
string(JSON source GET "${LAST_OUT}" ensembles 0 error_source)
if(NOT type STREQUAL "NULL" AND NOT source STREQUAL "blocks")
  message(FATAL_ERROR "a one-run fit gave an error for omega0_fit (${type}) not from its blocks (${source}): unknown is null")
endif()
# An ensemble folder is what its finished members are (issue #21 item 2), in fit, phase and
# predict --run; an unfinished member is left out and named.
expect_exit(0 "3 of 3 members used" ${MODEL} fit ${WORK}/e --json --no-spectrum)
string(JSON runs GET "${LAST_OUT}" ensembles 0 runs)
if(NOT runs EQUAL 3)
  message(FATAL_ERROR "the ensemble folder did not give its three members: ${LAST_OUT}")
endif()
file(MAKE_DIRECTORY ${WORK}/e/seed-0009)
file(COPY ${WORK}/e/seed-0001/config.toml DESTINATION ${WORK}/e/seed-0009)
expect_exit(0 "left out seed-0009 (not finished)" ${MODEL} fit ${WORK}/e --no-spectrum)
expect_exit(0 "seed-0003" ${MODEL} phase ${WORK}/e)
expect_exit(0 "" ${MODEL} predict --run ${WORK}/e --json)
string(JSON runs GET "${LAST_OUT}" runs)
if(NOT runs EQUAL 3)
  message(FATAL_ERROR "predict --run on the ensemble folder did not use its three members: ${LAST_OUT}")
endif()
file(REMOVE_RECURSE ${WORK}/e/seed-0009)
file(MAKE_DIRECTORY ${WORK}/none/seed-0001)
file(WRITE ${WORK}/none/seed-0001/config.toml "")
expect_exit(2 "an ensemble folder with no finished member" ${MODEL} fit ${WORK}/none)
# An ensemble is not written over a single run's folder (it would be read in place of the members).
expect_exit(0 "" ${SIM} run --out ${WORK}/single --set run.periods=5 --set run.transient_periods=0 --quiet)
expect_exit(2 "holds a single run; an ensemble needs a folder of its own" ${SIM} run --out ${WORK}/single --seeds 1-2 --set run.periods=5 --quiet)
expect_exit(0 "omega0 argmax of spectrum" ${MODEL} fit ${WORK}/e/seed-0001)
expect_exit(0 "S,A,omega_f" ${MODEL} fit ${WORK}/e/seed-0001 --csv)
expect_exit(2 "given twice" ${MODEL} fit ${WORK}/e/seed-0001 ${WORK}/e/seed-0001)
expect_exit(2 "given twice" ${MODEL} fit ${WORK}/e/seed-0001 ${WORK}/e/../e/seed-0001)
expect_exit(2 "a bootstrap needs an ensemble of at least 2 runs" ${MODEL} fit ${WORK}/e/seed-0001 --resample bootstrap)
expect_exit(2 "lfo-model: error:" ${MODEL} fit ${WORK}/e/seed-0001 --resample median)
# predict: the cushion model ω₀ = sqrt(1.67/6.68) = 0.5; --run gives the fitted ω₀ and diagnostics.
expect_exit(0 "omega0_cushion = 0.5 rad/t_g" ${MODEL} predict --rho-g 0.4 --m-s 6.4 --h-g 16.7 --h-cushion 6.68)
expect_exit(0 "gamma_eff = 2.5" ${MODEL} predict --rho-g 0.4 --m-s 6.4 --h-g 10 --omega0 0.5)
expect_exit(0 "" ${MODEL} predict --run ${WORK}/e/seed-0001 --json)
foreach(key omega0_fit omega0_acf omega0_cushion omega0_continuum omega0_thermodynamic gamma_eff h_offset ratio_cushion_fit)
  string(JSON type ERROR_VARIABLE err TYPE "${LAST_OUT}" ${key})
  if(err)
    message(FATAL_ERROR "lfo-model predict --run --json lacks ${key}")
  endif()
endforeach()
# predict --hydro --run takes the model's control parameters from the run's config: the same ω₀ as
# fit's omega0_hydro for that run, to the last digit (one function maps a config to the model);
# a control parameter given beside --run is a conflict, one line, exit 2.
expect_exit(0 "" ${MODEL} fit ${WORK}/e/seed-0001 --json --no-spectrum)
string(JSON w_fit GET "${LAST_OUT}" ensembles 0 omega0_hydro)
expect_exit(0 "" ${MODEL} predict --hydro --run ${WORK}/e/seed-0001 --json)
string(JSON w_pred GET "${LAST_OUT}" omega0_hydro)
string(JSON s_pred GET "${LAST_OUT}" strength)
if(NOT w_fit STREQUAL w_pred OR NOT s_pred EQUAL 400)
  message(FATAL_ERROR "predict --hydro --run gave omega0_hydro ${w_pred} at S = ${s_pred}; fit gave ${w_fit} for the same run")
endif()
expect_exit(2 "--hydro --run takes the control parameters from the run's config" ${MODEL} predict --hydro --run ${WORK}/e/seed-0001 --strength 100)
expect_exit(2 "--hydro --run takes the control parameters from the run's config" ${MODEL} predict --hydro --run ${WORK}/e/seed-0001 --periodic)
# The floor stress's keys (issue #22 item 5): Newton's law holds in every run (σ averages to the
# weight within 1%: the column's momentum change over 1000 T is far smaller), and in the LFO band
# the stress is the column's acceleration (coherence > 0.99, gain within 1%).
expect_exit(0 "" ${MODEL} fit ${WORK}/e --json --no-spectrum --no-hydro)
foreach(pair "stress_over_weight;0.99;1.01" "stress_coherence_lfo;0.99;1.0000001" "stress_newton_gain;0.99;1.01")
  list(GET pair 0 key)
  list(GET pair 1 lo)
  list(GET pair 2 hi)
  string(JSON x GET "${LAST_OUT}" ensembles 0 ${key})
  if(x LESS lo OR x GREATER hi)
    message(FATAL_ERROR "${key} = ${x} on the three-seed column: expected ${lo} … ${hi}")
  endif()
endforeach()
# lfo-model heat-flux (issue #22 item 4): a run without the tallies is bad input naming the key to
# set; with them, every bin's model and measured columns, and the flux the model puts through the
# column's middle is positive and finite (the floor heats from below).
expect_exit(2 "no /profiles/heat_flux (run it with --set output.heat_flux=true)" ${MODEL} heat-flux ${WORK}/e/seed-0001)
expect_exit(0 "" ${SIM} run --out ${WORK}/hf --set run.periods=300 --set run.transient_periods=20 --set output.heat_flux=true --quiet)
expect_exit(0 "" ${MODEL} heat-flux ${WORK}/hf --json)
foreach(key z phi T q_measured q_kinetic q_collisional q_fourier sink_measured sink_model knudsen p_weight p_eos)
  string(JSON type ERROR_VARIABLE err TYPE "${LAST_OUT}" 0 ${key})
  if(err OR NOT type STREQUAL "ARRAY")
    message(FATAL_ERROR "lfo-model heat-flux --json lacks the column ${key}: ${err}")
  endif()
endforeach()
expect_exit(0 "q_fourier" ${MODEL} heat-flux ${WORK}/hf --csv)
# An explicit input overrides the run's: h_g = 1.67 gives the thermodynamic ω₀ = 1 exactly.
expect_exit(0 "omega0_thermodynamic = 1 rad/t_g" ${MODEL} predict --run ${WORK}/e/seed-0001 --h-g 1.67)
