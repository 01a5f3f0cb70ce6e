#include "lfo/model/results_json.hpp"

#include <gsl/gsl_cdf.h>
#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "lfo/base/files.hpp"
#include "lfo/model/models.hpp"
#include "lfo/model/twophase.hpp"

namespace lfo::model {

namespace fs = std::filesystem;

nlohmann::json json_number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

namespace {
nlohmann::json num(double x) { return json_number(x); }
nlohmann::json num(const std::optional<double>& x) { return x ? num(*x) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json phase_indicators_json(const PhaseIndicators& i) {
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
nlohmann::json phase_json(const PhaseResult& r) {
  return {{"phase", std::string(to_string(r.phase))},
          {"phase_rule", r.rule},
          {"phase_indicators", phase_indicators_json(r.indicators)},
          {"rolls", r.phase == Phase::convection ? nlohmann::json(r.indicators.rolls) : nlohmann::json(0)}};
}

RunData read_run_with_summary(const fs::path& dir) {
  RunData r = read_run(dir);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  if (s.is_object() && s.contains("energy_budget") && s["energy_budget"].is_object() && s.contains("sim_time")) {
    const auto& d = s["energy_budget"]["dissipation"];
    const auto& t = s["sim_time"];
    if (d.is_number() && t.is_number() && t.get<double>() > 0) r.dissipation_rate = d.get<double>() / t.get<double>();
  }
  return r;
}

void write_spectrum_csv(const fs::path& path, const Spectrum& s, const Smoothed& sm, double omega) {
  std::ostringstream os;
  os.precision(10);
  os << "# omega [rad/t_g], omega/omega_drive, psd [d^2 t_g] (periodogram, " << s.dof
     << " degrees of freedom per bin); smoothed rows follow after a blank line\n";
  os << "omega,omega_over_drive,psd\n";
  for (std::size_t j = 0; j < s.omega.size(); ++j) os << s.omega[j] << ',' << s.omega[j] / omega << ',' << s.psd[j] << '\n';
  os << "\nomega,omega_over_drive,psd_smoothed\n";
  for (std::size_t j = 0; j < sm.omega.size(); ++j) os << sm.omega[j] << ',' << sm.omega[j] / omega << ',' << sm.psd[j] << '\n';
  lfo::base::write_file_atomic(path, os.str());
}

/// The averaged Welch estimate with its 95% band per bin (P̂ ν/χ²_ν(0.975), P̂ ν/χ²_ν(0.025)) and ν.
void write_welch_csv(const fs::path& path, const Spectrum& s, double omega) {
  std::ostringstream os;
  os.precision(10);
  os << "# Welch estimate (docs/model.md, Spectra): " << s.segments << " segments of " << s.length << " samples, dof " << s.dof
     << " per bin; psd_lo, psd_hi: its 95% interval\n";
  os << "omega,omega_over_drive,psd,psd_lo,psd_hi,dof\n";
  const double lo = s.dof / gsl_cdf_chisq_Pinv(0.975, s.dof), hi = s.dof / gsl_cdf_chisq_Pinv(0.025, s.dof);
  for (std::size_t j = 0; j < s.omega.size(); ++j)
    os << s.omega[j] << ',' << s.omega[j] / omega << ',' << s.psd[j] << ',' << s.psd[j] * lo << ',' << s.psd[j] * hi << ',' << s.dof << '\n';
  lfo::base::write_file_atomic(path, os.str());
}

nlohmann::json ensemble_json(const EnsembleAnalysis& a) {
  nlohmann::json g;
  g["lfo_version"] = LFO_VERSION;
  g["runs"] = a.dirs.size();
  g["seeds"] = a.seeds;
  g["S"] = num(a.S);
  g["A"] = a.A;
  g["lx"] = a.lx;
  g["ly"] = a.ly;
  g["omega_f"] = a.omega_f;
  g["omega0_unit"] = "rad/t_g";
  g["resampling"] = a.resampling == Resampling::jackknife ? "jackknife" : "bootstrap";
  g["error_source"] = a.error_source;  // "runs", "blocks" (one run's record in error_blocks blocks) or "none"
  g["error_blocks"] = a.error_blocks;
  for (const Quantity& q : a.quantities) {
    g[q.key] = num(q.value);
    if (q.key != "omega0_fft_bin_width") g[q.key + "_error"] = num(q.error);
  }
  g["omega0_fft_per_run"] = a.omega0_fft_per_run;
  g["omega0_over_omega_f"] = num(a.peak.omega0 / a.omega_f);
  g["f0"] = num(a.peak.omega0 / (2 * M_PI));
  g["fft_fit_disagree"] = a.fft_fit_disagree;
  g["lfo_resolved"] = a.lfo_resolved;
  g["fit_window"] = {a.fit.window_lo, a.fit.window_hi};
  g["fit_points"] = a.fit.points;
  g["fit_PL"] = num(a.fit.ok ? a.fit.PL : NAN);  // P_L of P = P_L ω_n⁴/((ω_n² − ω²)² + γ²ω²) [d² t_g]
  g["acf_max_lag"] = num(a.acf.max_lag);
  g["acf_amplitude"] = num(a.acf.ok ? a.acf.amplitude : NAN);
  g["plateau_ok"] = a.peak.plateau_ok;
  const PeakTest& t = a.peak_test;
  g["lfo_test"] = {{"omega0", num(t.omega0)}, {"peak_band", {t.peak_lo, t.peak_hi}}, {"low_band", {t.low_lo, t.low_hi}},
                   {"peak_bins", t.peak_bins}, {"low_bins", t.low_bins}, {"peak_psd", num(t.peak_psd)}, {"low_psd", num(t.low_psd)},
                   {"dof_peak", t.dof_peak}, {"dof_low", t.dof_low}, {"ratio", num(t.ratio)}, {"critical_ratio", num(t.critical_ratio)},
                   {"level", t.level}, {"trials", t.trials}, {"p_value", num(t.p_value)}, {"resolved", t.resolved}, {"why", t.why}};
  g["welch"] = {{"segment_length", a.welch.length}, {"segment_t_g", static_cast<double>(a.welch.length) * a.welch.dt},
                {"segments", a.welch.segments}, {"dof", a.welch.dof}, {"window", "hann"}, {"overlap", 0.5}};
  g["m_s_by_g_free"] = a.two_phase.m_s;
  g["g_free"] = a.g_free;
  g["gamma"] = a.gamma;
  g["omega0_continuum_by_g_free"] = nlohmann::json::array();
  for (double ms : a.two_phase.m_s) g["omega0_continuum_by_g_free"].push_back(omega0_continuum(a.two_phase.rho_g, ms, a.g));
  g["omega0_ode"] = num(a.omega0_ode);
  g["ratio_ode"] = num(a.omega0_ode / a.peak.omega0);
  g["ratio_ode_fit"] = num(a.omega0_ode / a.value("omega0_fit"));
  g["omega0_full_equation"] = num(a.omega0_full_equation);
  g["omega0_full_equation_corrected"] = num(a.omega0_full_equation_corrected);
  g["omega0_full_equation_note"] = a.omega0_full_equation_note;
  g["omega0_full_equation_corrected_note"] = a.omega0_full_equation_corrected_note;
  g["cushion"] = nlohmann::json::array();
  for (const Cushion& c : a.cushions)
    g["cushion"].push_back({{"fraction", c.fraction}, {"h_cushion", c.h_cushion}, {"zeta_edge", c.zeta_edge},
                            {"rho_plateau", c.rho_plateau}, {"omega0_cushion", omega0_cushion(c.h_cushion, a.gamma, a.g)}});
  g["warnings"] = a.warnings;
  return g;
}

hydro::Params hydro_params_of(const RunData& r) {
  toml::table cfg;
  try {
    cfg = toml::parse(r.config);
  } catch (const toml::parse_error& e) {
    throw InputError(r.dir.string() + ": its config attribute is not TOML: " + std::string(e.description()));
  }
  if (std::abs(r.g - 1.0) > 1e-12) throw InputError("the model is written for g = 1");
  hydro::Params p;
  p.amplitude = r.amplitude, p.strength = r.strength, p.lx = r.lx, p.ly = r.ly, p.filling = r.n / (r.lx * r.ly);
  p.restitution = cfg["collision"]["normal_restitution"].value_or(0.95);
  p.beta0 = cfg["collision"]["tangential_restitution"].value_or(0.95);
  p.friction = cfg["particles"]["rough"].value_or(true) ? cfg["collision"]["friction"].value_or(0.1) : 0.0;
  p.drive = cfg["drive"]["shape"].value_or(std::string("biparabolic")) == "sine" ? hydro::Drive::sine : hydro::Drive::biparabolic;
  for (const char* k : {"normal_restitution", "tangential_restitution", "friction"})
    if (cfg["wall_collision"][k] && cfg["wall_collision"][k].value<double>() != cfg["collision"][k].value<double>())
      throw InputError(std::string("the model takes one set of collision parameters; this run's wall_collision.") + k + " differs");
  p.side_walls = cfg["box"]["x"].value_or(std::string("wall")) == "wall" || cfg["box"]["y"].value_or(std::string("wall")) == "wall";
  return p;
}

void add_hydro(nlohmann::json& g, const RunData& r) {
  for (const char* k : {"omega0_hydro", "Q_hydro", "z_cm_hydro", "phi_max_hydro", "ratio_hydro_fit"}) g[k] = nullptr;
  g["hydro_note"] = "";
  try {
    const hydro::Prediction h = hydro::predict(hydro_params_of(r));
    g["omega0_hydro"] = h.modes.lfo.omega0, g["Q_hydro"] = h.modes.lfo.Q;
    g["z_cm_hydro"] = h.steady.z_cm, g["phi_max_hydro"] = h.steady.phi_max;
    if (g["omega0_fit"].is_number()) g["ratio_hydro_fit"] = h.modes.lfo.omega0 / g["omega0_fit"].get<double>();
  } catch (const std::exception& e) {
    g["hydro_note"] = e.what();
  }
}

nlohmann::json fit_json(const std::vector<RunData>& runs, const FitOptions& o, const std::map<std::string, nlohmann::json>& point_of,
                        std::vector<std::string>& notes) {
  std::vector<EnsembleAnalysis> ensembles;
  nlohmann::json out = nlohmann::json::array();
  for (const auto& members : group_ensembles(runs)) {
    std::vector<const RunData*> rs;
    for (std::size_t i : members) rs.push_back(&runs[i]);
    if (o.ensemble.resampling == Resampling::bootstrap && rs.size() < 2)
      throw InputError(rs.front()->dir.string() + ": a bootstrap needs an ensemble of at least 2 runs (this one has 1)");
    ensembles.push_back(analyse_ensemble(rs, o.ensemble));
    const EnsembleAnalysis& a = ensembles.back();
    nlohmann::json g = ensemble_json(a);
    // The ensemble's state: the label of each member (default thresholds), and the commonest.
    std::map<std::string, int> votes;
    for (const RunData* r : rs)
      if (r->phase.present) ++votes[std::string(to_string(classify(r->phase).phase))];
    g["phase"] = nullptr;
    g["phase_runs"] = votes;
    for (const auto& [label, n] : votes)
      if (g["phase"].is_null() || n > votes[g["phase"].get<std::string>()]) g["phase"] = label;
    if (const auto it = point_of.find(rs.front()->dir.string()); it != point_of.end()) g.update(it->second);
    if (o.hydro) add_hydro(g, *rs.front());
    // The averaged spectrum: in the run folder (one run) or beside the ensemble's folders, where
    // that folder is writable; a read-only folder gets none (spectrum_file null, one note).
    g["spectrum_file"] = nullptr;
    g["spectrum_welch_file"] = nullptr;
    if (o.write_spectra) {
      const fs::path where = rs.size() == 1 ? fs::path(rs.front()->dir) : fs::path(rs.front()->dir).parent_path();
      try {
        write_spectrum_csv(where / "spectrum.csv", a.spectrum, a.smoothed, a.omega_f);
        g["spectrum_file"] = (where / "spectrum.csv").string();
        write_welch_csv(where / "spectrum_welch.csv", a.welch, a.omega_f);
        g["spectrum_welch_file"] = (where / "spectrum_welch.csv").string();
      } catch (const std::exception& e) {
        notes.push_back(std::string("no spectrum.csv written (") + e.what() + ")");
      }
    }
    out.push_back(g);
  }
  nlohmann::json laws = nlohmann::json::array();
  for (const PowerLawRow& l : power_laws(ensembles))
    laws.push_back({{"A", l.A}, {"lx", l.lx}, {"ly", l.ly}, {"quantity", l.quantity}, {"unit", l.unit}, {"prefactor", l.law.a}, {"exponent", l.law.b},
                    {"exponent_low", l.law.b_low}, {"exponent_high", l.law.b_high}, {"confidence", l.law.level},
                    {"r2", l.law.r2}, {"points", l.law.points}});
  return {{"ensembles", out}, {"power_laws", laws}};
}

/// The hydrodynamic model's JSON (keys are a public contract: omega0_hydro, Q_hydro, z_cm_hydro,
/// phi_max_hydro, ... — docs/model.md "Hydrodynamic model").
nlohmann::json hydro_json(const hydro::Prediction& r) {
  const hydro::Steady& s = r.steady;
  const hydro::Mode& m = r.modes.lfo;
  nlohmann::json j;
  j["model"] = "hydro";
  j["amplitude"] = r.params.amplitude, j["strength"] = r.params.strength, j["filling"] = r.params.filling;
  j["restitution"] = r.params.restitution, j["beta0"] = r.params.beta0, j["friction"] = r.params.friction;
  j["lx"] = r.params.lx, j["ly"] = r.params.ly, j["side_walls"] = r.params.side_walls;
  j["drive"] = r.params.drive == hydro::Drive::sine ? "sine" : "biparabolic";
  j["omega"] = std::sqrt(r.params.strength) / r.params.amplitude;
  j["omega0_unit"] = "rad/t_g";
  j["omega0_hydro"] = m.omega0, j["Q_hydro"] = m.Q, j["omega_d_hydro"] = m.omega_d, j["growth_hydro"] = m.growth;
  j["mode_cluster_share"] = m.cluster_share;
  j["z_cm_hydro"] = s.z_cm, j["phi_max_hydro"] = s.phi_max, j["z_phi_max_hydro"] = s.z_phi_max;
  j["density_inversion_hydro"] = s.density_inversion, j["T_floor_hydro"] = s.T_floor, j["energy_input_hydro"] = s.energy_input;
  j["e_eff"] = s.e_eff, j["e_wall_eff"] = s.e_wall, j["rotational_ratio"] = s.rotational_ratio;
  j["rho_g_hydro"] = s.rho_g, j["m_g_hydro"] = s.m_g, j["m_s_hydro"] = s.m_s, j["h_g_hydro"] = s.h_g;
  j["h_cushion_hydro"] = s.h_cushion > 0 ? nlohmann::json(s.h_cushion) : nlohmann::json();
  j["omega0_continuum_hydro"] = num(r.omega0_continuum > 0 ? r.omega0_continuum : NAN);
  j["omega0_thermodynamic_hydro"] = r.omega0_thermodynamic;
  j["omega0_cushion_hydro"] = num(r.omega0_cushion > 0 ? r.omega0_cushion : NAN);
  nlohmann::json others = nlohmann::json::array();
  for (const auto& o : r.modes.others) others.push_back({{"omega0", o.omega0}, {"Q", o.Q}, {"omega_d", o.omega_d}, {"growth", o.growth}});
  j["modes_next"] = others;
  j["cells"] = r.params.cells, j["mode_cells"] = r.params.mode_cells;
  j["energy_balance"] = s.energy_balance, j["pseudo_steps"] = s.pseudo_steps, j["newton_iterations"] = s.newton_iterations;
  return j;
}

nlohmann::json phase_row_json(const RunData& r, const PhaseThresholds& t) {
  if (!r.phase.present)
    throw InputError(r.dir.string() + ": the run has no phase observer (output.phase = false, or written before lfo 0.2)");
  nlohmann::json j = phase_json(classify(r.phase, t));
  j["dir"] = r.dir.string();
  j["S"] = num(r.strength), j["A"] = num(r.amplitude), j["gamma"] = num(r.gamma), j["lx"] = r.lx, j["ly"] = r.ly, j["seed"] = r.seed;
  return j;
}

}  // namespace lfo::model
