# librun: studies of runs (namespace lfo::run) — run folders and their lock, running one run and
# many (checkpoints, stop requests, progress), ensembles, resume planning, sweeps, shards and the
# manifest. It joins libsim (the engine) and libmodel (the phase annotation); neither includes it.
# lfo-sim, lfo-model and the Python module are thin layers over it.
# The SLURM array template is compiled in (lfo-sim sweep --slurm writes it), as the default config is.
file(READ ${PROJECT_SOURCE_DIR}/data/slurm/sweep-array.sbatch LFO_SLURM_TEMPLATE_TEXT)
configure_file(src/slurm_template.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/slurm_template.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/slurm/sweep-array.sbatch)

add_library(lfo_run
  src/folder.cpp
  src/runner.cpp
  src/slurm.cpp
  src/sweep.cpp
  src/sweep_spec.cpp
)
add_library(lfo::run ALIAS lfo_run)
set_target_properties(lfo_run PROPERTIES EXPORT_NAME run OUTPUT_NAME lfo_run)
target_include_directories(lfo_run PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_features(lfo_run PUBLIC cxx_std_20)
target_link_libraries(lfo_run
  PUBLIC lfo::sim lfo::model lfo::base nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:lfo_warnings> $<BUILD_INTERFACE:lfo_version>)
lfo_enable_ipo(lfo_run LIBRARY)
