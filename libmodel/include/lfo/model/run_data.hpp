// Reading a run folder written by lfo-sim (docs/file-formats.md) without libsim: the HDF5 file is
// the interface. Analysis codes may instead fill RunData in memory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lfo/model/phase.hpp"
#include "lfo/model/spectrum.hpp"
#include "lfo/model/twophase.hpp"

namespace lfo::model {

struct RunData {
  std::filesystem::path dir;
  std::string config;        ///< the run's resolved config (TOML text)
  std::string ensemble_key;  ///< the run.h5 attribute `ensemble_key` (a hash of the resolved config without
                             ///< the seed); older folders: the config text without its seed line
  std::int64_t seed = -1;    ///< the run's init.seed (−1: not recorded)
  double n = 0, lx = 0, ly = 0, g = 1, amplitude = 0, omega = 0, period = 0, strength = 0, gamma = 0;
  double sample_interval = 0;
  TimeSeries z_cm;                 ///< z_cm(t) after the transient
  std::vector<double> wall_z;
  std::vector<double> n_below;
  std::vector<std::vector<double>> n_solid;  ///< per g_free
  std::vector<double> g_free;
  BinnedProfile centred;           ///< ρ*(ζ), number density
  PhaseData phase;                 ///< the phase observer's data (phase.present: recorded)

  TwoPhaseInput two_phase_input() const;
};

/// Reads DIR/run.h5; throws InputError naming the file and what is missing or malformed.
RunData read_run(const std::filesystem::path& dir);

}  // namespace lfo::model
