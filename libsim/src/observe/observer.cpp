#include "lfo/sim/observe/observer.hpp"


namespace lfo::sim::observe {

namespace {
constexpr io::Member<FieldBin, double> kFieldBinMembers[] = {
    {".count", &FieldBin::count}, {".vx", &FieldBin::vx}, {".vy", &FieldBin::vy}, {".vz", &FieldBin::vz}, {".v2", &FieldBin::v2}};
}  // namespace

void save_bins(io::SectionWriter& w, const std::string& name, const std::vector<FieldBin>& bins) {
  io::put_records(w, name, bins, kFieldBinMembers);
}

std::vector<FieldBin> restore_bins(const io::SectionReader& r, const std::string& name) { return io::get_records(r, name, kFieldBinMembers); }

}  // namespace lfo::sim::observe
