#include "lfo/model/twophase.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lfo/model/models.hpp"
#include "lfo/model/spectrum.hpp"

namespace lfo::model {
namespace {
void require_finite(const std::vector<double>& x, const char* name) {
  for (std::size_t k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k])) throw InputError(std::string(name) + "[" + std::to_string(k) + "] is not finite (NaN or inf)");
}
}  // namespace

TwoPhase two_phase(const TwoPhaseInput& in) {
  if (in.z_cm.empty()) throw InputError("z_cm series is empty");
  if (in.n_below.size() != in.z_cm.size()) throw InputError("n_below and z_cm differ in length");
  if (!(in.base_area > 0) || !(in.particles > 0)) throw InputError("base area and particle number must be > 0");
  require_finite(in.z_cm, "z_cm");
  require_finite(in.n_below, "n_below");
  TwoPhase out;
  out.F = in.particles / in.base_area;
  out.h_g = mean(in.z_cm);  // physics.md §6.6: h_g = <z_cm> (lab frame, mean floor at 0)
  if (!(out.h_g > 0)) throw InputError("h_g = <z_cm> = " + std::to_string(out.h_g) + " is out of range: allowed > 0");
  if (!in.wall_z.empty()) {
    if (in.wall_z.size() != in.z_cm.size()) throw InputError("wall_z and z_cm differ in length");
    double s = 0;
    for (std::size_t k = 0; k < in.z_cm.size(); ++k) s += in.z_cm[k] - in.wall_z[k] - 0.5;
    out.h_g_floor = s / static_cast<double>(in.z_cm.size());
  }
  const double below = mean(in.n_below);
  if (!(below > 0)) throw InputError("no particle below z_cm: rho_g would be 0");
  out.m_g = below / in.base_area;
  out.rho_g = out.m_g / out.h_g;
  for (const auto& col : in.n_solid) {
    if (col.size() != in.z_cm.size()) throw InputError("n_solid and z_cm differ in length");
    require_finite(col, "n_solid");
    const double ms = mean(col) / in.base_area;
    if (!(ms > 0)) throw InputError("m_s = 0: no particle in the solid phase above z_cm");
    out.m_s.push_back(ms);
  }
  // Profile-based check (physics.md §6.6): ζ_s = lowest ζ > 0 above which ρ* stays below
  // 0.1 max ρ*; m_s' = ∫_0^{ζ_s} ρ* dζ.
  const BinnedProfile& p = in.centred;
  if (!p.value.empty() && p.value.size() == p.centre.size() && p.bin > 0) {
    const double top = *std::max_element(p.value.begin(), p.value.end());
    std::size_t last = 0;
    for (std::size_t k = 0; k < p.value.size(); ++k)
      if (p.centre[k] > 0 && p.value[k] >= 0.1 * top) last = k;
    double integral = 0;
    for (std::size_t k = 0; k <= last; ++k)
      if (p.centre[k] > 0) integral += p.value[k] * p.bin;
    out.m_s_profile = integral;
  }
  return out;
}

}  // namespace lfo::model
