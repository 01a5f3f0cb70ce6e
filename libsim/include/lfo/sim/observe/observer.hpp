// The observers' common interface (physics.md §6). An observer records one quantity at every
// sample time after the transient; the recorder (recorder.hpp) reads the engine's state once per
// sample into a SampleView and hands it to each. An observer
//   * samples:  sample(view), in the order of the samples;
//   * checkpoints: save/restore its own named sections ("NAME.*", io/sections.hpp), and on
//     restore checks them against the config and the restored series (a forged checkpoint is
//     refused, issue #12.7);
//   * writes:   its datasets into run.h5 (write), in its own group or beside others in /series.
// Adding a quantity is one new observer file and one line in Recorder's constructor
// (docs/engine.md, "Observers: what it takes to add one"); an analysis code adds its own with
// Recorder::add_observer, without touching libsim.
// Units: d, t_g, m = 1; lab frame unless said.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "lfo/sim/drive.hpp"
#include "lfo/sim/io/sections.hpp"
#include "lfo/sim/params.hpp"
#include "lfo/sim/vec3.hpp"

namespace lfo::sim {
struct Statistics;
namespace io {
class H5Group;
}
}  // namespace lfo::sim

namespace lfo::sim::observe {

/// The state at one sample time, read from the engine once and shared by every observer.
/// Particles in their initial numbering (the engine's storage order is its own business).
struct SampleView {
  double t = 0.0;
  WallState wall;
  const std::vector<Vec3>& r;  ///< positions [d]
  const std::vector<Vec3>& v;  ///< velocities [d/t_g]
  const std::vector<Vec3>& w;  ///< angular velocities [1/t_g]
  double z_cm = 0.0;           ///< Σ z / N, computed once per sample [d]
  bool strobe = false;         ///< t = (n + 1/4) T: the wall at its maximum
  const Statistics& engine;    ///< the engine's running counters (impulses, virial) at t
};

/// What restore may check an observer's sections against: the restored sample series and the
/// restored engine (its N and its bound on speeds).
struct RestoreContext {
  std::size_t samples = 0;  ///< samples taken before the checkpoint
  std::size_t strobes = 0;  ///< of them at t = (n + 1/4) T
  const std::vector<double>* time = nullptr;  ///< their times [t_g]
  std::size_t particles = 0;                                     ///< N
  double speed = std::numeric_limits<double>::infinity();  ///< no particle was faster [d/t_g]

  /// Sums over `samples` samples of at most N particles each (issue #25 item 3: a forged NaN,
  /// 10^300 or negative count in an observer's sums was written as a result): every number
  /// finite, `count` within 0 … N × samples, each linear sum within ±count × speed, each square
  /// within 0 … count × speed² (`spin_squares`: ½-weighted I|ω|², ω up to 10³ × speed). Throws
  /// "checkpoint state is inconsistent: WHAT".
  void check_sums(const char* what, double count, std::initializer_list<double> linear, std::initializer_list<double> squares,
                  std::initializer_list<double> spin_squares = {}) const;
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void sample(const SampleView& s) = 0;
  virtual void save(io::SectionWriter& w) const = 0;
  virtual void restore(const io::SectionReader& r, const RestoreContext& c) = 0;
  /// Writes the observer's datasets into the run file's root group.
  virtual void write(const io::H5Group& file) const = 0;
};

/// Sums of one bin of a 2-D (x, z) field: the lab-frame fields and the phase observer's windowed
/// floor-frame ones.
struct FieldBin {
  double count = 0, vx = 0, vy = 0, vz = 0, v2 = 0;
  void add(double x, double y, double z) { count += 1, vx += x, vy += y, vz += z, v2 += x * x + y * y + z * z; }
};

/// Columns of the 2-D fields: bins of output.field_bin across l_x (at least one).
inline std::int32_t field_columns(const Params& p) {
  return std::max(1, static_cast<std::int32_t>(std::ceil(p.box.lx / p.output.field_bin - 1e-9)));
}

/// The means of 2-D field bins summed over `samples` samples, appended as columns: number
/// density count/(samples h² l_y), mean velocity V, and T_g = (m/3)(⟨|v|²⟩ − |V|²) (NaN where a
/// bin is empty). One conversion for /fields and /phase.
struct FieldMeans {
  std::vector<double> dens, vx, vy, vz, T;
  void add(const FieldBin& b, double samples, double h, double ly) {
    const double inv = b.count > 0 ? 1.0 / b.count : std::numeric_limits<double>::quiet_NaN();
    const double Vx = b.vx * inv, Vy = b.vy * inv, Vz = b.vz * inv;
    dens.push_back(b.count / (samples * h * h * ly));
    vx.push_back(Vx), vy.push_back(Vy), vz.push_back(Vz);
    T.push_back((b.v2 * inv - (Vx * Vx + Vy * Vy + Vz * Vz)) / 3.0);
  }
};

/// FieldBin as five named sections (NAME.count, NAME.vx, …) of a checkpoint; restored bins are
/// checked with RestoreContext::check_sums.
void save_bins(io::SectionWriter& w, const std::string& name, const std::vector<FieldBin>& bins);
std::vector<FieldBin> restore_bins(const io::SectionReader& r, const std::string& name, const RestoreContext& c);

}  // namespace lfo::sim::observe
