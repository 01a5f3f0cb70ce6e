// The phase label and its indicators as JSON: one layout for summary.json (lfo-sim) and
// `lfo-model phase` / `lfo-model fit` (docs/phase.md lists the keys).
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>

#include "lfo/model/phase.hpp"

namespace lfo::tools {

inline nlohmann::json phase_indicators_json(const lfo::model::PhaseIndicators& i) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  auto nums = [&](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  return {{"z_max", num(i.z_max)},
          {"phi_max", num(i.phi_max)},
          {"phi_bot", num(i.phi_bot)},
          {"phi_bot_max", num(i.phi_bot_max)},
          {"bed_doubling", num(i.bed_doubling)},
          {"density_inversion", num(i.density_inversion)},
          {"lift", num(i.lift)},
          {"inhomogeneity", num(i.inhomogeneity)},
          {"mean_flow", num(i.mean_flow)},
          {"rolls", i.rolls},
          {"persistent_windows", i.persistent_windows},
          {"windows", i.windows},
          {"window_mean_flow", nums(i.window_mean_flow)},
          {"window_inhomogeneity", nums(i.window_inhomogeneity)},
          {"window_rolls", i.window_rolls},
          {"c2", num(i.c2)},
          {"c2_2t", num(i.c2_2t)},
          {"c2_flight", num(i.c2_flight)},
          {"x_mode", i.x_mode},
          {"x_mode_share", num(i.x_mode_share)},
          {"kurtosis", num(i.kurtosis)},
          {"kurtosis_all", num(i.kurtosis_all)}};
}

/// `phase`, `phase_rule`, `phase_indicators`, `rolls` (the keys of summary.json).
inline nlohmann::json phase_json(const lfo::model::PhaseResult& r) {
  return {{"phase", std::string(lfo::model::to_string(r.phase))},
          {"phase_rule", r.rule},
          {"phase_indicators", phase_indicators_json(r.indicators)},
          {"rolls", r.phase == lfo::model::Phase::convection ? nlohmann::json(r.indicators.rolls) : nlohmann::json(0)}};
}

}  // namespace lfo::tools
