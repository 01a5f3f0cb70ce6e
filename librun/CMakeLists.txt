# librun: studies of runs (namespace lfo::run) — run folders and their lock, running one run and
# many (checkpoints, stop requests, progress), ensembles, resume planning, sweeps, shards and the
# manifest. It joins libsim (the engine) and libmodel (the phase annotation); neither includes it.
# lfo-sim, lfo-model and the Python module are thin layers over it.
add_library(lfo_run
  src/folder.cpp
  src/runner.cpp
  src/sweep.cpp
  src/sweep_spec.cpp
)
add_library(lfo::run ALIAS lfo_run)
set_target_properties(lfo_run PROPERTIES EXPORT_NAME run OUTPUT_NAME lfo_run)
target_include_directories(lfo_run PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lfo_run PUBLIC cxx_std_20)
target_link_libraries(lfo_run
  PUBLIC lfo::sim lfo::model lfo::base nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:lfo_warnings> $<BUILD_INTERFACE:lfo_version>)
lfo_enable_ipo(lfo_run LIBRARY)
