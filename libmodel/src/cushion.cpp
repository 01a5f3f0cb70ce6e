#include "lfo/model/cushion.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lfo/model/models.hpp"

namespace lfo::model {

BinnedProfile box_average(const BinnedProfile& p, double width) {
  if (!(p.bin > 0) || !(width > p.bin)) return p;
  BinnedProfile out = p;
  const double h = 0.5 * width;
  const long m = static_cast<long>(std::ceil(h / p.bin - 0.5));  // bins reached on each side
  const long n = static_cast<long>(p.value.size());
  for (long i = 0; i < n; ++i) {
    double s = 0;
    for (long j = -m; j <= m; ++j) {
      const double lo = std::max(-h, (static_cast<double>(j) - 0.5) * p.bin), hi = std::min(h, (static_cast<double>(j) + 0.5) * p.bin);
      if (hi > lo && i + j >= 0 && i + j < n) s += p.value[static_cast<std::size_t>(i + j)] * (hi - lo);
    }
    out.value[static_cast<std::size_t>(i)] = s / width;
  }
  return out;
}

Cushion cushion_height(const BinnedProfile& raw, double mean_z_cm, double fraction, double smoothing) {
  if (!(fraction > 0 && fraction < 1)) throw InputError("cushion fraction f = " + std::to_string(fraction) + " is out of range: allowed (0, 1)");
  if (!(smoothing >= 0) || !std::isfinite(smoothing)) throw InputError("cushion smoothing must be a finite width >= 0 d");
  if (raw.value.empty() || raw.value.size() != raw.centre.size()) throw InputError("the centred profile is empty or malformed");
  if (!std::isfinite(mean_z_cm)) throw InputError("<z_cm> is not finite");
  for (double v : raw.value)
    if (!std::isfinite(v) || v < 0) throw InputError("the centred profile holds a negative or non-finite density");
  const BinnedProfile p = box_average(raw, smoothing);
  const double top = *std::max_element(p.value.begin(), p.value.end());
  if (!(top > 0)) throw InputError("the centred profile is zero everywhere: no cluster");
  Cushion c;
  c.fraction = fraction;
  c.smoothing = smoothing;
  double sum = 0;
  int n = 0;
  for (double v : p.value)
    if (v >= 0.8 * top) sum += v, ++n;  // physics.md §7.5 [PROPOSAL]
  c.rho_plateau = sum / n;
  const double threshold = fraction * c.rho_plateau;
  // Start at the highest bin at or below ζ = 0 that belongs to the cluster.
  std::size_t k = p.centre.size();
  for (std::size_t i = 0; i < p.centre.size(); ++i)
    if (p.centre[i] <= 0 && p.value[i] >= threshold) k = i;
  if (k == p.centre.size()) throw InputError("the centred profile has no dense cluster at or below z_cm (rho* < f rho_plateau for every zeta <= 0)");
  // Walk down to the first bin below the threshold.
  while (k > 0 && p.value[k - 1] >= threshold) --k;
  if (k == 0) throw InputError("the centred profile's cluster reaches its lowest bin: no dilute cushion below it");
  const double z0 = p.centre[k - 1], z1 = p.centre[k], v0 = p.value[k - 1], v1 = p.value[k];
  c.zeta_edge = z0 + (threshold - v0) / (v1 - v0) * (z1 - z0);  // v0 < threshold ≤ v1
  c.h_cushion = mean_z_cm + c.zeta_edge;
  if (!(c.h_cushion > 0))
    throw InputError("h_cushion = <z_cm> + zeta_edge = " + std::to_string(c.h_cushion) + " is out of range: allowed > 0");
  return c;
}

}  // namespace lfo::model
