#include "lfo/sim/observe/fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lfo/sim/io/h5_write.hpp"

namespace lfo::sim::observe {

FieldsObserver::FieldsObserver(const Params& p)
    : bin_(p.output.field_bin), z0_(p.drive.shape == DriveShape::none ? 0.0 : -p.drive.amplitude),
      window_end_(p.derived.field_window > 0.0 ? p.derived.transient + p.derived.field_window : std::numeric_limits<double>::infinity()),
      ly_(p.box.ly), nx_(field_columns(p)) {}

void FieldsObserver::sample(const SampleView& s) {
  if (!(s.t < window_end_)) return;
  ++samples_;
  for (std::size_t i = 0; i < s.r.size(); ++i) {
    const Vec3 &r = s.r[i], &v = s.v[i];
    const auto ix = std::clamp(static_cast<std::int32_t>(std::floor(r.x / bin_)), 0, nx_ - 1);
    const auto iz = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((r.z - z0_) / bin_)));
    const std::size_t idx = static_cast<std::size_t>(iz) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(ix);
    if (idx >= bins_.size()) bins_.resize((static_cast<std::size_t>(iz) + 1) * static_cast<std::size_t>(nx_));
    bins_[idx].add(v.x, v.y, v.z);
  }
}

void FieldsObserver::save(io::SectionWriter& w) const {
  w.put("fields.samples", samples_);
  save_bins(w, "fields.bins", bins_);
}

void FieldsObserver::restore(const io::SectionReader& r, const RestoreContext& c) {
  r.get("fields.samples", samples_);
  bins_ = restore_bins(r, "fields.bins", c);
  if (samples_ < 0 || static_cast<std::size_t>(samples_) > c.samples || bins_.size() % static_cast<std::size_t>(nx_) != 0 ||
      bins_.size() > (std::size_t{1} << 28))
    throw std::runtime_error("checkpoint state is inconsistent: the 2-D fields do not fit the config");
}

void FieldsObserver::write(const io::H5Group& file) const {
  const io::H5Group g = file.group("fields");
  const auto nx = static_cast<hsize_t>(nx_);
  const hsize_t nz = bins_.size() / nx;
  const double fs = static_cast<double>(std::max<std::int64_t>(1, samples_));
  std::vector<double> x(nx), z(nz);
  FieldMeans c;
  for (hsize_t i = 0; i < nx; ++i) x[i] = (static_cast<double>(i) + 0.5) * bin_;
  for (hsize_t i = 0; i < nz; ++i) z[i] = z0_ + (static_cast<double>(i) + 0.5) * bin_;
  for (const FieldBin& b : bins_) c.add(b, fs, bin_, ly_);
  g.attr("samples", fs);
  g.attr("bin", bin_);
  g.dataset("x", x, {nx}, "d", "bin centres in x");
  g.dataset("z", z, {nz}, "d", "bin centres in z (lab frame)");
  g.dataset("number_density", c.dens, {nz, nx}, "d^-3", "averaged over y and the field window; [z][x]");
  g.dataset("velocity_x", c.vx, {nz, nx}, "d/t_g", "mean velocity; [z][x]");
  g.dataset("velocity_z", c.vz, {nz, nx}, "d/t_g", "mean velocity; [z][x]");
  g.dataset("temperature", c.T, {nz, nx}, "m d^2/t_g^2", "(m/3)<|v - V|^2>; [z][x]");
}

}  // namespace lfo::sim::observe
