#include "lfo/sim/observe/snapshots.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "lfo/sim/io/files.hpp"

namespace lfo::sim::observe {

SnapshotObserver::SnapshotObserver(const Params& p, std::filesystem::path dir)
    : dir_(std::move(dir)), start_(p.derived.transient), interval_(p.derived.snapshot_interval),
      inertia_(moment_of_inertia(p)) {}

void SnapshotObserver::sample(const SampleView& s) {
  const double dts = interval_;
  if (!(dts > 0) || dir_.empty() || s.t < start_ + static_cast<double>(next_) * dts - 1e-9 * dts) return;
  const std::size_t n = s.r.size();
  std::ostringstream os;
  os.precision(17);
  os << "# vtk DataFile Version 3.0\nlfo snapshot t = " << s.t << " t_g (lab frame, d = 1)\nASCII\nDATASET POLYDATA\n";
  os << "POINTS " << n << " double\n";
  for (const Vec3& r : s.r) os << r.x << ' ' << r.y << ' ' << r.z << '\n';
  os << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) os << "1 " << i << '\n';
  os << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) os << kRadius << '\n';
  os << "VECTORS velocity double\n";
  for (const Vec3& v : s.v) os << v.x << ' ' << v.y << ' ' << v.z << '\n';
  os << "VECTORS angular_velocity double\n";
  for (const Vec3& w : s.w) os << w.x << ' ' << w.y << ' ' << w.z << '\n';
  os << "SCALARS kinetic_energy double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) os << 0.5 * norm2(s.v[i]) + 0.5 * inertia_ * norm2(s.w[i]) << '\n';
  os << "SCALARS id int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) os << i << '\n';
  char name[64];
  std::snprintf(name, sizeof name, "snapshot-%06lld.vtk", static_cast<long long>(next_));
  io::write_file_atomic(dir_ / name, os.str());
  ++next_;
  while (start_ + static_cast<double>(next_) * dts <= s.t) ++next_;
}

void SnapshotObserver::restore(const io::SectionReader& r, const RestoreContext&) {
  r.get("snapshots.next", next_);
  if (next_ < 0) throw std::runtime_error("checkpoint state is inconsistent: the snapshot counter is negative");
}

}  // namespace lfo::sim::observe
