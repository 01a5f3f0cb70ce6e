// The run folder (docs/file-formats.md):
//   config.toml      the resolved configuration, runnable as it is
//   run.h5           every series, profile and field, each with its units as attributes
//   summary.json     the engine's statistics and the run's averages (io/summary.hpp)
//   profile_lab.csv, profile_floor.csv, profile_centred.csv   quick-look copies of the profiles
//   checkpoint.bin   the last checkpoint (format version, checksum); removed when the run ends
//   final_state.bin  the particles' state at the end (init.kind = "continue" starts from it)
//   snapshots/       snapshot-NNNNNN.vtk
// Every file is written atomically (a temporary name, then a rename).
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "lfo/base/error.hpp"
#include <string>

#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

namespace lfo::sim::io {

/// A checkpoint that cannot be used (missing, corrupt, another format or another config).
class CheckpointError : public lfo::Error {
 public:
  explicit CheckpointError(const std::string& what) : lfo::Error(lfo::ErrorKind::checkpoint, what) {}
};

inline constexpr std::uint32_t kCheckpointVersion = 9;  // 9: named typed sections (io/sections.hpp), one per observer; 8: the phase observer

/// Keys a caller adds to summary.json from the finished run.h5 (lfo-sim: the phase label, which
/// libmodel computes; libsim knows no analysis).
using SummaryAnnotation = std::function<nlohmann::json(const std::filesystem::path& run_h5)>;

/// Writes run.h5, the CSV profiles and summary.json into `dir` (all or nothing); returns the summary.
nlohmann::json write_outputs(const std::filesystem::path& dir, const Simulation& sim, const observe::Recorder& rec,
                             double wall_seconds, const std::string& config_toml, const SummaryAnnotation& annotate = {});

/// The particles' final positions, velocities and spins (final_state.bin: framed like a
/// checkpoint, format 1), from which `init.kind = "continue"` starts another run.
std::string final_state_bytes(const Simulation& sim);
/// The same file for given states at time t (tests, and tools that write a starting state).
std::string final_state_bytes(const ParticleStates& st, double t);
/// Reads `run_dir`/final_state.bin; throws CheckpointError naming what is wrong.
ParticleStates read_final_state(const std::filesystem::path& run_dir);

/// The run's starting particles: the lattice (lattice.hpp), or with init.kind = "continue" the
/// final state of init.continue_from, checked against this config's N and box.
ParticleStates starting_state(const Params& p);

/// Writes `dir`/checkpoint.bin: magic, version, payload size, FNV-1a checksum, payload (config
/// text, wall seconds so far, engine state, recorder state).
void write_checkpoint(const std::filesystem::path& dir, const Simulation& sim, const observe::Recorder& rec,
                      double wall_seconds, const std::string& config_toml);

/// Restores a checkpoint into `sim` and `rec` (built from the same config); returns the wall
/// seconds spent before it. Throws CheckpointError naming what is wrong.
double read_checkpoint(const std::filesystem::path& dir, Simulation& sim, observe::Recorder& rec,
                       const std::string& config_toml);

}  // namespace lfo::sim::io
