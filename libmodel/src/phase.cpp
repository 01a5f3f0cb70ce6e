#include "lfo/model/phase.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "lfo/model/models.hpp"

namespace lfo::model {
namespace {

constexpr double kA = 0.5;  // particle radius a = d/2

bool finite(double x) { return std::isfinite(x); }

/// Sums over the dense rows of one window's (or the whole run's) field.
struct LayerStats {
  double inhomogeneity = PhaseIndicators::nan, mean_flow = PhaseIndicators::nan;
  int rolls = 0;
};

/// The dense-layer indicators of a field given as per-bin weights (∝ particle counts) and means:
/// `weight(iz, ix)`, `get(iz, ix, vx, vy, vz, T)`.
template <class Weight, class Get>
LayerStats layer_stats(const PhaseData& d, double z_max, const PhaseThresholds& t, Weight weight, Get get) {
  LayerStats s;
  const std::size_t nx = d.nx;
  std::vector<double> col(nx, 0.0);
  double flow = 0, thermal = 0;
  for (std::size_t iz = 0; iz < d.rows; ++iz) {
    const double zc = (static_cast<double>(iz) + 0.5) * d.bin;
    if (std::fabs(zc - z_max) >= t.dense_half_width) continue;
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const double c = weight(iz, ix);
      if (!(c > 0)) continue;
      double vx, vy, vz, T;
      get(iz, ix, vx, vy, vz, T);
      col[ix] += c;
      if (finite(vx) && finite(vz) && finite(T)) {
        flow += c * (vx * vx + vy * vy + vz * vz);
        thermal += c * 3.0 * T;
      }
    }
  }
  if (thermal > 0) s.mean_flow = flow / thermal;
  // H over the bins whose x range keeps a from the side walls: a bin touching a wall holds
  // centres over only part of its width, and would read low in every state.
  std::vector<double> inner;
  for (std::size_t ix = 0; ix < nx; ++ix) {
    const double x0 = static_cast<double>(ix) * d.bin, x1 = x0 + d.bin;
    if (!d.x_walls || (x0 >= kA - 1e-9 && x1 <= d.lx - kA + 1e-9)) inner.push_back(col[ix]);
  }
  if (inner.size() >= 2) {
    double m = 0, v = 0;
    for (double c : inner) m += c;
    m /= static_cast<double>(inner.size());
    for (double c : inner) v += (c - m) * (c - m);
    if (m > 0) s.inhomogeneity = std::sqrt(v / static_cast<double>(inner.size())) / m;
  }
  // Rolls: sign changes of the running mean of V_z(x) in the row holding z'_max, ignoring speeds
  // below roll_noise √(3 T_g) of the layer (sampling noise).
  const auto row = static_cast<std::size_t>(std::max(0.0, std::floor(z_max / d.bin)));
  if (row < d.rows && nx >= 2) {
    std::vector<double> vz(nx, 0.0);
    std::vector<bool> ok(nx, false);
    for (std::size_t ix = 0; ix < nx; ++ix) {
      double a, b, c, T;
      get(row, ix, a, b, c, T);
      ok[ix] = weight(row, ix) > 0 && finite(c);
      vz[ix] = ok[ix] ? c : 0.0;
    }
    const int half = std::max(0, t.smoothing_bins / 2);
    std::vector<double> smooth(nx, 0.0);
    for (std::size_t ix = 0; ix < nx; ++ix) {
      double s2 = 0;
      int k = 0;
      for (int j = -half; j <= half; ++j) {
        const auto m = static_cast<std::ptrdiff_t>(ix) + j;
        if (m < 0 || m >= static_cast<std::ptrdiff_t>(nx) || !ok[static_cast<std::size_t>(m)]) continue;
        s2 += vz[static_cast<std::size_t>(m)], ++k;
      }
      smooth[ix] = k > 0 ? s2 / k : 0.0;
    }
    double weight_sum = 0;
    for (double x : col) weight_sum += x;
    const double floor_speed = thermal > 0 && weight_sum > 0 ? t.roll_noise * std::sqrt(thermal / weight_sum) : 0.0;
    int sign = 0;
    for (double v : smooth) {
      if (std::fabs(v) <= floor_speed) continue;
      const int sg = v > 0 ? 1 : -1;
      if (sign != 0 && sg != sign) ++s.rolls;
      sign = sg;
    }
  }
  return s;
}

}  // namespace

std::string_view to_string(Phase p) {
  switch (p) {
    case Phase::bouncing_bed: return "bouncing_bed";
    case Phase::bursts: return "bursts";
    case Phase::undulations: return "undulations";
    case Phase::leidenfrost: return "leidenfrost";
    case Phase::convection: return "convection";
    case Phase::gas: return "gas";
    case Phase::unclassified: return "unclassified";
  }
  return "unclassified";
}

namespace {
struct ThresholdSpec {
  const char* name;
  double PhaseThresholds::*field;
  int PhaseThresholds::*ifield;
  double lo, hi;
};
constexpr ThresholdSpec kThresholds[] = {
    {"gas_phi_max", &PhaseThresholds::gas_phi_max, nullptr, 0, 1},
    {"gas_di", &PhaseThresholds::gas_di, nullptr, 0, 1e3},
    {"convection_mean_flow", &PhaseThresholds::convection_mean_flow, nullptr, 0, 1e3},
    {"convection_h", &PhaseThresholds::convection_h, nullptr, 0, 1e3},
    {"convection_windows", nullptr, &PhaseThresholds::convection_windows, 1, 65536},
    {"undulation_c2", &PhaseThresholds::undulation_c2, nullptr, -1, 1},
    {"undulation_mode_share", &PhaseThresholds::undulation_mode_share, nullptr, 0, 1},
    {"leidenfrost_di", &PhaseThresholds::leidenfrost_di, nullptr, 0, 1e3},
    {"leidenfrost_lift", &PhaseThresholds::leidenfrost_lift, nullptr, 0, 1e4},
    {"leidenfrost_phi_bot", &PhaseThresholds::leidenfrost_phi_bot, nullptr, 0, 1},
    {"leidenfrost_mean_flow", &PhaseThresholds::leidenfrost_mean_flow, nullptr, 0, 1e3},
    {"leidenfrost_h", &PhaseThresholds::leidenfrost_h, nullptr, 0, 1e3},
    {"bursts_kurtosis", &PhaseThresholds::bursts_kurtosis, nullptr, 1, 1e6},
    {"bed_phi_bot", &PhaseThresholds::bed_phi_bot, nullptr, 0, 1},
    {"bed_di", &PhaseThresholds::bed_di, nullptr, 0, 1e3},
    {"min_width_h", &PhaseThresholds::min_width_h, nullptr, 0, 1e6},
    {"dense_half_width", &PhaseThresholds::dense_half_width, nullptr, 0.01, 1e4},
    {"smoothing_bins", nullptr, &PhaseThresholds::smoothing_bins, 1, 1001},
    {"roll_noise", &PhaseThresholds::roll_noise, nullptr, 0, 10},
};
}  // namespace

std::vector<std::string> PhaseThresholds::names() {
  std::vector<std::string> out;
  for (const auto& s : kThresholds) out.emplace_back(s.name);
  return out;
}

void PhaseThresholds::set(std::string_view name, double value) {
  for (const auto& s : kThresholds) {
    if (name != s.name) continue;
    auto num = [](double x) {
      char b[32];
      std::snprintf(b, sizeof b, "%g", x);
      return std::string(b);
    };
    if (!(value >= s.lo && value <= s.hi) || (s.ifield && value != std::floor(value)))
      throw InputError("phase threshold " + std::string(name) + " = " + num(value) + " is out of range: allowed " +
                       (s.ifield ? "integers " : "") + "[" + num(s.lo) + ", " + num(s.hi) + "]");
    if (s.field) this->*s.field = value;
    else this->*s.ifield = static_cast<int>(value);
    return;
  }
  std::string all;
  for (const auto& s : kThresholds) all += (all.empty() ? "" : ", ") + std::string(s.name);
  throw InputError("unknown phase threshold '" + std::string(name).substr(0, 40) + "': allowed " + all);
}

PhaseIndicators phase_indicators(const PhaseData& d, const PhaseThresholds& t) {
  if (!d.present) throw InputError("the run has no phase observer (run.h5 /phase; output.phase = false, or written before lfo 0.2)");
  PhaseIndicators ind;
  // φ(z'): maximum, near-floor mean, inversion, lift.
  const auto& pz = d.phi_floor;
  double sum_bot = 0;
  int n_bot = 0;
  for (std::size_t k = 0; k < pz.centre.size(); ++k) {
    const double z = pz.centre[k], phi = pz.value[k];
    if (!finite(phi)) continue;
    if (!(phi <= ind.phi_max)) ind.phi_max = phi, ind.z_max = z;  // first maximum (NaN start)
    if (z >= kA && z <= kA + 2.0) sum_bot += phi, ++n_bot;
  }
  if (n_bot > 0) ind.phi_bot = sum_bot / n_bot;
  for (double x : d.phi_bot)
    if (finite(x) && !(x <= ind.phi_bot_max)) ind.phi_bot_max = x;
  if (ind.phi_bot > 0) ind.density_inversion = ind.phi_max / ind.phi_bot;
  else if (ind.phi_max > 0) ind.density_inversion = std::numeric_limits<double>::infinity();
  if (finite(ind.z_max)) ind.lift = ind.z_max - kA;

  // The dense layer: whole run and window by window.
  const std::size_t plane = d.rows * d.nx, W = d.windows();
  if (d.density.size() != W * plane || d.vx.size() != W * plane || d.vz.size() != W * plane || d.temperature.size() != W * plane)
    throw InputError("phase data: the field arrays do not match windows × rows × columns");
  const bool has_vy = d.vy.size() == W * plane;
  if (finite(ind.z_max) && plane > 0) {
    auto at = [&](std::size_t w, std::size_t iz, std::size_t ix) { return w * plane + iz * d.nx + ix; };
    for (std::size_t w = 0; w < W; ++w) {
      const LayerStats s = layer_stats(
          d, ind.z_max, t, [&](std::size_t iz, std::size_t ix) { return d.density[at(w, iz, ix)]; },
          [&](std::size_t iz, std::size_t ix, double& vx, double& vy, double& vz, double& T) {
            const std::size_t k = at(w, iz, ix);
            vx = d.vx[k], vy = has_vy ? d.vy[k] : 0.0, vz = d.vz[k], T = d.temperature[k];
          });
      ind.window_mean_flow.push_back(s.mean_flow);
      ind.window_inhomogeneity.push_back(s.inhomogeneity);
      ind.window_rolls.push_back(s.rolls);
    }
    // Whole run: the windows' sums pooled (weights = samples × density; means recombined).
    std::vector<double> c(plane, 0.0), sx(plane, 0.0), sy(plane, 0.0), sz(plane, 0.0), s2(plane, 0.0);
    for (std::size_t w = 0; w < W; ++w)
      for (std::size_t k = 0; k < plane; ++k) {
        const double wt = d.density[w * plane + k] * d.window_samples[w];
        if (!(wt > 0)) continue;
        const double vx = d.vx[w * plane + k], vy = has_vy ? d.vy[w * plane + k] : 0.0, vz = d.vz[w * plane + k];
        c[k] += wt, sx[k] += wt * vx, sy[k] += wt * vy, sz[k] += wt * vz;
        s2[k] += wt * (3.0 * d.temperature[w * plane + k] + vx * vx + vy * vy + vz * vz);
      }
    const LayerStats s = layer_stats(
        d, ind.z_max, t, [&](std::size_t iz, std::size_t ix) { return c[iz * d.nx + ix]; },
        [&](std::size_t iz, std::size_t ix, double& vx, double& vy, double& vz, double& T) {
          const std::size_t k = iz * d.nx + ix;
          vx = sx[k] / c[k], vy = sy[k] / c[k], vz = sz[k] / c[k];
          T = (s2[k] / c[k] - (vx * vx + vy * vy + vz * vz)) / 3.0;
        });
    ind.mean_flow = s.mean_flow, ind.inhomogeneity = s.inhomogeneity, ind.rolls = s.rolls;
    // Persistence: the longest run of consecutive windows that each convect with the same R.
    int run = 0, best = 0, prev_r = -1;
    for (std::size_t w = 0; w < W; ++w) {
      const bool conv = d.lx >= t.min_width_h && ind.window_mean_flow[w] > t.convection_mean_flow &&
                        ind.window_inhomogeneity[w] > t.convection_h && ind.window_rolls[w] >= 1;
      run = conv ? (ind.window_rolls[w] == prev_r ? run + 1 : 1) : 0;
      prev_r = conv ? ind.window_rolls[w] : -1;
      best = std::max(best, run);
    }
    ind.persistent_windows = best;
  }
  ind.windows = static_cast<int>(W);

  // Period doubling: of the bed as a whole (the lag-1 correlation of its stroboscopic mean
  // height), and C2 of its x-profile with the dominant x-mode (undulations).
  const std::size_t nx = d.nx, ns = nx > 0 ? d.bed_height.size() / nx : 0;
  if (ns >= 3) {
    std::vector<double> hm;
    for (std::size_t n = 0; n < ns; ++n) {
      double m = 0;
      int k = 0;
      for (std::size_t x = 0; x < nx; ++x)
        if (finite(d.bed_height[n * nx + x])) m += d.bed_height[n * nx + x], ++k;
      hm.push_back(k > 0 ? m / k : PhaseIndicators::nan);
    }
    double mean = 0;
    int k = 0;
    for (double h : hm)
      if (finite(h)) mean += h, ++k;
    mean /= std::max(k, 1);
    double num = 0, den = 0;
    for (std::size_t n = 0; n + 1 < hm.size(); ++n)
      if (finite(hm[n]) && finite(hm[n + 1])) num += (hm[n] - mean) * (hm[n + 1] - mean), den += (hm[n] - mean) * (hm[n] - mean);
    if (den > 0) ind.bed_doubling = num / den;
  }
  if (nx >= 2 && ns >= 2) {
    std::vector<double> dh(ns * nx, PhaseIndicators::nan);
    for (std::size_t n = 0; n < ns; ++n) {
      double m = 0;
      int k = 0;
      for (std::size_t x = 0; x < nx; ++x)
        if (finite(d.bed_height[n * nx + x])) m += d.bed_height[n * nx + x], ++k;
      if (k == 0) continue;
      m /= k;
      for (std::size_t x = 0; x < nx; ++x) dh[n * nx + x] = d.bed_height[n * nx + x] - m;
    }
    // C2 at a lag of `lag` stroboscopic samples.
    auto c2_at = [&](std::size_t lag) {
      double num = 0, den = 0;
      for (std::size_t n = 0; n + lag < ns; ++n)
        for (std::size_t x = 0; x < nx; ++x) {
          const double a = dh[n * nx + x], b = dh[(n + lag) * nx + x];
          if (finite(a) && finite(b)) num += a * b, den += a * a;
        }
      return den > 0 ? num / den : PhaseIndicators::nan;
    };
    ind.c2 = c2_at(1);
    ind.c2_2t = ns >= 3 ? c2_at(2) : PhaseIndicators::nan;
    // One flight apart: a bed bouncing with period 2T lands in every other period, so its shapes
    // at consecutive strobes belong to one flight (in the air, on the floor); the next flight's
    // shape is 2T later.
    ind.c2_flight = ind.bed_doubling < -0.5 ? ind.c2_2t : ind.c2;
    std::vector<double> power(nx / 2 + 1, 0.0);
    for (std::size_t n = 0; n < ns; ++n)
      for (std::size_t k = 1; k < power.size(); ++k) {
        double re = 0, im = 0;
        for (std::size_t x = 0; x < nx; ++x) {
          const double v = finite(dh[n * nx + x]) ? dh[n * nx + x] : 0.0;
          const double ph = 2.0 * std::numbers::pi * static_cast<double>(k * x) / static_cast<double>(nx);
          re += v * std::cos(ph), im -= v * std::sin(ph);
        }
        power[k] += re * re + im * im;
      }
    double total = 0;
    for (std::size_t k = 1; k < power.size(); ++k) total += power[k];
    if (total > 0) {
      const auto best = std::max_element(power.begin() + 1, power.end());
      ind.x_mode = static_cast<int>(best - power.begin());
      ind.x_mode_share = *best / total;
    }
  }

  // Intermittency: kurtosis of the stroboscopic kinetic energy, of the whole series and of each
  // of W equal parts (W = the observer's windows). The rule reads the smallest part: eruptions
  // recur in every window, while a transient not yet relaxed lifts only the first.
  auto kurtosis = [](const double* e, std::size_t n) {
    if (n < 4) return PhaseIndicators::nan;
    double m = 0;
    for (std::size_t k = 0; k < n; ++k) m += e[k];
    m /= static_cast<double>(n);
    double m2 = 0, m4 = 0;
    for (std::size_t k = 0; k < n; ++k) m2 += (e[k] - m) * (e[k] - m), m4 += (e[k] - m) * (e[k] - m) * (e[k] - m) * (e[k] - m);
    m2 /= static_cast<double>(n), m4 /= static_cast<double>(n);
    return m2 > 0 ? m4 / (m2 * m2) : PhaseIndicators::nan;
  };
  const auto& e = d.strobe_kinetic;
  ind.kurtosis_all = kurtosis(e.data(), e.size());
  const std::size_t parts = std::max<std::size_t>(1, W);
  for (std::size_t k = 0; k < parts; ++k) {
    const std::size_t a = k * e.size() / parts, b = (k + 1) * e.size() / parts;
    const double kk = kurtosis(e.data() + a, b - a);
    if (finite(kk) && !(kk >= ind.kurtosis)) ind.kurtosis = kk;
  }
  return ind;
}

PhaseResult classify(const PhaseIndicators& ind, double lx, const PhaseThresholds& t) {
  PhaseResult r;
  r.indicators = ind;
  const bool wide = lx >= t.min_width_h;
  const bool bed = ind.phi_bot_max > t.bed_phi_bot && ind.density_inversion < t.bed_di;
  if (ind.phi_max < t.gas_phi_max && ind.density_inversion < t.gas_di) {
    r.phase = Phase::gas, r.rule = "1 gas: phi_max < gas_phi_max and DI < gas_di";
  } else if (wide && ind.mean_flow > t.convection_mean_flow && ind.inhomogeneity > t.convection_h && ind.rolls >= 1 &&
             ind.persistent_windows >= (ind.windows > 0 ? std::min(t.convection_windows, ind.windows) : t.convection_windows)) {
    // A run shorter than convection_windows windows: every window it has must convect with one R.
    r.phase = Phase::convection;
    r.rule = ind.windows <= 0 || ind.windows >= t.convection_windows
                 ? "2 convection: K_mf, H above, R >= 1 in >= convection_windows consecutive windows"
                 : "2 convection: K_mf, H above, R >= 1 in all " + std::to_string(ind.windows) + " of the run's windows (fewer than convection_windows = " +
                       std::to_string(t.convection_windows) + ": persistence not tested; a longer run tests it)";
  } else if (ind.c2_flight < t.undulation_c2 && ind.x_mode >= 1 && ind.x_mode_share > t.undulation_mode_share) {
    r.phase = Phase::undulations, r.rule = "3 undulations: C2 one flight apart < undulation_c2 with a dominant x-mode";
  } else if (ind.density_inversion > t.leidenfrost_di && ind.lift > t.leidenfrost_lift && ind.phi_bot_max < t.leidenfrost_phi_bot &&
             ind.mean_flow < t.leidenfrost_mean_flow && (!wide || ind.inhomogeneity < t.leidenfrost_h)) {
    r.phase = Phase::leidenfrost, r.rule = "4 leidenfrost: DI, lift above, phi_bot_max, K_mf (and H) below";
  } else if (bed && ind.kurtosis > t.bursts_kurtosis) {
    r.phase = Phase::bursts, r.rule = "5 bursts: a bouncing bed with kurtosis > bursts_kurtosis";
  } else if (bed) {
    r.phase = Phase::bouncing_bed, r.rule = "6 bouncing_bed: phi_bot_max > bed_phi_bot and DI < bed_di";
  } else {
    r.phase = Phase::unclassified, r.rule = "no rule matched";
  }
  return r;
}

}  // namespace lfo::model
