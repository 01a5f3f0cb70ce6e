#include "lfo/sim/observe/phase_observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "lfo/sim/io/h5_write.hpp"
#include "observe/slab.hpp"

namespace lfo::sim::observe {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

PhaseObserver::PhaseObserver(const Params& p)
    : p_(p), inertia_(moment_of_inertia(p)), bin_(p.output.field_bin),
      window_(p.derived.phase_window), nx_(field_columns(p)),
      phi_bot_sum_(kPhaseBins, 0.0), phi_bot_n_(kPhaseBins, 0) {
  kinetic_.reserve(static_cast<std::size_t>(p.derived.samples));
}

void PhaseObserver::sample(const SampleView& s) {
  const bool strobe = s.strobe;
  const std::size_t n = s.r.size();
  const double t = s.t;
  const WallState& w = s.wall;
  double kinetic = 0.0, slab = 0.0;
  // The window of this sample; a new one starts empty (rows grow with the particles' heights).
  const auto wk = static_cast<std::size_t>(std::max(0.0, std::floor((t - p_.derived.transient) / window_ * (1.0 + 1e-12))));
  if (wk >= windows_.size()) windows_.resize(wk + 1), window_n_.resize(wk + 1, 0);
  std::vector<FieldBin>& field = windows_[wk];
  ++window_n_[wk];
  if (strobe) column_z_.assign(static_cast<std::size_t>(nx_), {});
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &r = s.r[i], &v = s.v[i], &om = s.w[i];
    kinetic += 0.5 * norm2(v) + 0.5 * inertia_ * norm2(om);
    const double zf = r.z - w.z;  // floor frame
    // The sphere's share of the slab z' ∈ [a, a + 2], division-free (slab.hpp).
    slab += std::max(0.0, sphere_volume_below(kRadius + 2.0 - zf) - sphere_volume_below(kRadius - zf));
    const auto ix = static_cast<std::size_t>(std::clamp(static_cast<std::int32_t>(std::floor(r.x / bin_)), 0, nx_ - 1));
    const auto iz = static_cast<std::size_t>(std::max(0.0, std::floor(zf / bin_)));
    const std::size_t idx = iz * static_cast<std::size_t>(nx_) + ix;
    if (idx >= field.size()) field.resize((iz + 1) * static_cast<std::size_t>(nx_));
    field[idx].add(v.x, v.y, v.z - w.v);
    if (strobe) column_z_[ix].push_back(zf);
  }
  kinetic_.push_back(kinetic);
  if (p_.derived.period > 0) {
    const double cycles = t / (2.0 * p_.derived.period);  // over two periods
    const int k = std::clamp(static_cast<int>(std::floor((cycles - std::floor(cycles)) * kPhaseBins + 1e-9)), 0, kPhaseBins - 1);
    phi_bot_sum_[static_cast<std::size_t>(k)] += slab / (p_.box.lx * p_.box.ly * 2.0);
    ++phi_bot_n_[static_cast<std::size_t>(k)];
  }
  if (strobe) {
    // h(x, n): the mean z' of the upper half (the larger ⌈n/2⌉ heights) of each x bin.
    for (auto& col : column_z_) {
      if (col.empty()) {
        bed_height_.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const std::size_t half = col.size() / 2;
      std::nth_element(col.begin(), col.begin() + static_cast<std::ptrdiff_t>(half), col.end());
      double sum = 0.0;
      for (std::size_t k = half; k < col.size(); ++k) sum += col[k];
      bed_height_.push_back(sum / static_cast<double>(col.size() - half));
    }
  }
}

void PhaseObserver::save(io::SectionWriter& w) const {
  w.put("phase.phi_bot_sum", phi_bot_sum_), w.put("phase.phi_bot_samples", phi_bot_n_);
  w.put("phase.windows", static_cast<std::uint64_t>(windows_.size()));
  for (std::size_t k = 0; k < windows_.size(); ++k) save_bins(w, "phase.window." + std::to_string(k), windows_[k]);
  w.put("phase.window_samples", window_n_), w.put("phase.bed_height", bed_height_), w.put("phase.kinetic_energy", kinetic_);
}

void PhaseObserver::restore(const io::SectionReader& r, const RestoreContext& c) {
  const std::size_t samples = c.samples, strobes = c.strobes;
  r.get("phase.phi_bot_sum", phi_bot_sum_), r.get("phase.phi_bot_samples", phi_bot_n_);
  std::uint64_t nw = 0;
  r.get("phase.windows", nw);
  // At most one window per sample (a forged count must not allocate without bound).
  if (nw > samples + 1) throw std::runtime_error("checkpoint state is inconsistent: more phase windows than samples");
  windows_.assign(static_cast<std::size_t>(nw), {});
  for (std::size_t k = 0; k < windows_.size(); ++k) windows_[k] = restore_bins(r, "phase.window." + std::to_string(k), c);
  r.get("phase.window_samples", window_n_), r.get("phase.bed_height", bed_height_), r.get("phase.kinetic_energy", kinetic_);
  bool ok = phi_bot_sum_.size() == kPhaseBins && phi_bot_n_.size() == kPhaseBins && window_n_.size() == windows_.size() &&
            kinetic_.size() == samples && bed_height_.size() == strobes * static_cast<std::size_t>(nx_);
  std::int64_t total = 0;
  for (std::size_t k = 0; ok && k < windows_.size(); ++k) {
    ok = windows_[k].size() % static_cast<std::size_t>(nx_) == 0 && window_n_[k] >= 0;
    total += window_n_[k];
  }
  for (std::int64_t m : phi_bot_n_) ok = ok && m >= 0 && static_cast<std::size_t>(m) <= samples;
  for (double x : phi_bot_sum_) ok = ok && std::isfinite(x) && x >= 0;
  for (double x : bed_height_) ok = ok && std::isfinite(x);
  for (double x : kinetic_) ok = ok && std::isfinite(x) && x >= 0;
  ok = ok && static_cast<std::size_t>(total) == samples;
  if (!ok) throw std::runtime_error("checkpoint state is inconsistent: the phase observer's sums do not fit the config");
}

void PhaseObserver::write(const io::H5Group& file) const {
  // /phase: the sums as means (docs/file-formats.md; physics.md §8).
  const PhaseObserver& ph = *this;
  const Params& p = p_;
  const io::H5Group g = file.group("phase");
  const auto P = static_cast<hsize_t>(kPhaseBins);
  std::vector<double> pc(P), phi(P);
  for (hsize_t k = 0; k < P; ++k) {
    pc[k] = 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(P);
    const auto n = ph.phi_bot_samples()[k];
    phi[k] = n > 0 ? ph.phi_bot_sum()[k] / static_cast<double>(n) : kNaN;
  }
  g.attr("window", ph.window());
  g.attr("bin", ph.bin());
  g.dataset("phase", pc, {P}, "T", "phase over two drive periods, (t mod 2T)/T, at the centres of the phi_bot bins");
  g.dataset("phi_bot", phi, {P}, "1", "packing fraction in the floor-frame slab z' in [a, a + 2] per drive-phase bin (physics.md 8)");
  const auto nx = static_cast<hsize_t>(ph.nx());
  const auto W = static_cast<hsize_t>(ph.windows().size());
  hsize_t rows = 0;
  for (const auto& f : ph.windows()) rows = std::max<hsize_t>(rows, f.size() / nx);
  const double h = ph.bin();
  std::vector<double> x(nx), z(rows), start(W);
  FieldMeans c;
  for (hsize_t i = 0; i < nx; ++i) x[i] = (static_cast<double>(i) + 0.5) * h;
  for (hsize_t i = 0; i < rows; ++i) z[i] = (static_cast<double>(i) + 0.5) * h;
  for (hsize_t w = 0; w < W; ++w) {
    start[w] = p.derived.transient + static_cast<double>(w) * ph.window();
    const auto& f = ph.windows()[w];
    const double s = static_cast<double>(std::max<std::int64_t>(1, ph.window_samples()[w]));
    for (hsize_t k = 0; k < rows * nx; ++k) c.add(k < f.size() ? f[k] : FieldBin{}, s, h, p.box.ly);
  }
  g.dataset("x", x, {nx}, "d", "bin centres in x");
  g.dataset("z", z, {rows}, "d", "bin centres in z' = z - z_w(t) (floor frame)");
  g.dataset("window_start", start, {W}, "t_g", "start of each averaging window");
  g.dataset("window_samples", ph.window_samples(), {W}, "samples", "samples in each window");
  g.dataset("number_density", c.dens, {W, rows, nx}, "d^-3", "per window, averaged over y; [window][z'][x]");
  g.dataset("velocity_x", c.vx, {W, rows, nx}, "d/t_g", "mean velocity per window; [window][z'][x]");
  g.dataset("velocity_y", c.vy, {W, rows, nx}, "d/t_g", "mean velocity per window; [window][z'][x]");
  g.dataset("velocity_z", c.vz, {W, rows, nx}, "d/t_g", "mean velocity relative to the floor per window; [window][z'][x]");
  g.dataset("temperature", c.T, {W, rows, nx}, "m d^2/t_g^2", "(m/3)<|v - V|^2> per window, floor frame; [window][z'][x]");
  const hsize_t ns = bed_height_.size() / nx;
  g.dataset("bed_height", ph.bed_height(), {ns, nx}, "d",
          "stroboscopic local bed height h(x, n): mean z' of the upper half of each x bin at t = (n + 1/4) T");
  const hsize_t k = kinetic_.size();
  file.group("series").dataset("kinetic_energy", kinetic_, {k}, "m d^2/t_g^2", "total kinetic energy, translational + rotational (lab frame)");
}

}  // namespace lfo::sim::observe
