#include "lfo/sim/observe/observer.hpp"

#include <stdexcept>

namespace lfo::sim::observe {

namespace {
constexpr io::Member<FieldBin, double> kFieldBinMembers[] = {
    {".count", &FieldBin::count}, {".vx", &FieldBin::vx}, {".vy", &FieldBin::vy}, {".vz", &FieldBin::vz}, {".v2", &FieldBin::v2}};
}  // namespace

void save_bins(io::SectionWriter& w, const std::string& name, const std::vector<FieldBin>& bins) {
  io::put_records(w, name, bins, kFieldBinMembers);
}

std::vector<FieldBin> restore_bins(const io::SectionReader& r, const std::string& name, const RestoreContext& c) {
  std::vector<FieldBin> bins = io::get_records(r, name, kFieldBinMembers);
  for (const FieldBin& b : bins) c.check_sums("a 2-D field's sums", b.count, {b.vx, b.vy, b.vz}, {b.v2});
  return bins;
}

void RestoreContext::check_sums(const char* what, double count, std::initializer_list<double> linear, std::initializer_list<double> squares,
                                std::initializer_list<double> spin_squares) const {
  // Slack for the sums' round-off (relative 1e-9, far above it).
  const double n_max = static_cast<double>(particles) * static_cast<double>(samples) * (1.0 + 1e-9);
  bool ok = count >= 0 && count <= n_max;
  const double s = speed * (1.0 + 1e-9), spin = 1e3 * s;
  for (double x : linear) ok = ok && std::isfinite(x) && std::fabs(x) <= count * s;
  for (double x : squares) ok = ok && std::isfinite(x) && x >= 0 && x <= count * s * s;
  for (double x : spin_squares) ok = ok && std::isfinite(x) && x >= 0 && x <= count * spin * spin;
  if (!ok) throw std::runtime_error(std::string("checkpoint state is inconsistent: ") + what);
}

}  // namespace lfo::sim::observe
