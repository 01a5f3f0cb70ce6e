# libsim: the event-driven simulator (namespace lfo::sim).

# The built-in default config is data/configs/column.toml, compiled in.
file(READ ${PROJECT_SOURCE_DIR}/data/configs/column.toml LFO_DEFAULT_CONFIG_TEXT)
configure_file(src/default_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/default_config.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/configs/column.toml)

add_library(lfo_sim
  src/calendar.cpp
  src/config.cpp
  src/config_schema.cpp
  src/drive.cpp
  src/engine/cell_grid.cpp
  src/engine/diagnostics.cpp
  src/engine/neighbour_lists.cpp
  src/engine/state.cpp
  src/engine/riding.cpp
  src/lattice.cpp
  src/params.cpp
  src/pair_kernel.cpp
  src/predict.cpp
  src/simulation.cpp
  src/io/summary.cpp
  src/io/h5_write.cpp
  src/io/run_folder.cpp
  src/observe/fields.cpp
  src/observe/floor_stress.cpp
  src/observe/heat_flux.cpp
  src/observe/moments.cpp
  src/observe/observer.cpp
  src/observe/phase_observer.cpp
  src/observe/profiles.cpp
  src/observe/recorder.cpp
  src/observe/series.cpp
  src/observe/snapshots.cpp
)
add_library(lfo::sim ALIAS lfo_sim)
set_target_properties(lfo_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME lfo_sim)
target_include_directories(lfo_sim
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(lfo_sim PUBLIC cxx_std_20)
target_link_libraries(lfo_sim
  PUBLIC nlohmann_json::nlohmann_json lfo::base
  PRIVATE tomlplusplus::tomlplusplus HDF5::HDF5 $<BUILD_INTERFACE:lfo_warnings> $<BUILD_INTERFACE:lfo_version>)
# std::sqrt without the errno branch (lfo never reads errno): 2% fewer instructions per collision
# (callgrind), bit-identical results.
target_compile_options(lfo_sim PRIVATE -fno-math-errno -fno-trapping-math)
if(LFO_CHECK_INVARIANTS)
  target_compile_definitions(lfo_sim PUBLIC LFO_CHECK_INVARIANTS=1)
endif()
lfo_enable_ipo(lfo_sim LIBRARY)
