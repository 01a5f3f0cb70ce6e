#include "lfo/sim/observe/observer.hpp"

#include <stdexcept>

namespace lfo::sim::observe {

void save_bins(io::SectionWriter& w, const std::string& name, const std::vector<FieldBin>& bins) {
  std::vector<double> c[5];
  for (const FieldBin& b : bins) c[0].push_back(b.count), c[1].push_back(b.vx), c[2].push_back(b.vy), c[3].push_back(b.vz), c[4].push_back(b.v2);
  const char* part[5] = {".count", ".vx", ".vy", ".vz", ".v2"};
  for (int k = 0; k < 5; ++k) w.put(name + part[k], c[k]);
}

std::vector<FieldBin> restore_bins(const io::SectionReader& r, const std::string& name) {
  std::vector<double> c[5];
  const char* part[5] = {".count", ".vx", ".vy", ".vz", ".v2"};
  for (int k = 0; k < 5; ++k) r.get(name + part[k], c[k]);
  for (int k = 1; k < 5; ++k)
    if (c[k].size() != c[0].size()) throw std::runtime_error("checkpoint state is inconsistent: the sections of " + name + " differ in length");
  std::vector<FieldBin> bins(c[0].size());
  for (std::size_t i = 0; i < bins.size(); ++i) bins[i] = FieldBin{c[0][i], c[1][i], c[2][i], c[3][i], c[4][i]};
  return bins;
}

}  // namespace lfo::sim::observe
