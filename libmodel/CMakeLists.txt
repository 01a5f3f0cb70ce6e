# libmodel: two-phase inputs, the models, their ODEs, spectra and fits (namespace lfo::model).
# It never includes or links libsim: its input is data (run folders or in-memory series).
add_library(lfo_model
  src/cushion.cpp
  src/ensemble.cpp
  src/fits.cpp
  src/forcing.cpp
  src/hydro_local.cpp
  src/hydro_modes.cpp
  src/hydro_steady.cpp
  src/hydro_transport.cpp
  src/least_squares.cpp
  src/lfo_fit.cpp
  src/models.cpp
  src/ode.cpp
  src/phase.cpp
  src/results_json.cpp
  src/run_data.cpp
  src/spectrum.cpp
  src/twophase.cpp
)
add_library(lfo::model ALIAS lfo_model)
set_target_properties(lfo_model PROPERTIES EXPORT_NAME model OUTPUT_NAME lfo_model)
target_include_directories(lfo_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lfo_model PUBLIC cxx_std_20)
target_link_libraries(lfo_model
  PUBLIC lfo::base nlohmann_json::nlohmann_json
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::kinsol_shared SUNDIALS::nvecserial_shared Eigen3::Eigen GSL::gsl PkgConfig::FFTW3 HDF5::HDF5
          tomlplusplus::tomlplusplus $<BUILD_INTERFACE:lfo_warnings> $<BUILD_INTERFACE:lfo_version>)
