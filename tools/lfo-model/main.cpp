// lfo-model: the LFO frequency from a run's spectrum beside the models' predictions (libmodel).
// Thin: parse, call libmodel, print. Exit codes: 0 success, 1 runtime failure, 2 bad input.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lfo/model/fits.hpp"
#include "lfo/model/models.hpp"
#include "lfo/model/ode.hpp"
#include "lfo/model/run_data.hpp"
#include "lfo/model/spectrum.hpp"
#include "lfo/model/twophase.hpp"

#include "../common/command_line.hpp"

namespace {

namespace fs = std::filesystem;
using namespace lfo::model;

constexpr int kExitOk = 0, kExitRuntime = 1, kExitBadInput = 2;

nlohmann::json num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
std::string fmt(double x) {
  if (!std::isfinite(x)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", x);
  return b;
}

/// ω₀ of the paper's forced oscillator (physics.md §7.1), integrated from its S-free rest.
double ode_prediction(double rho_g, double m_s, double m_g, double S, double A, double g) {
  if (!(S > 0) || !(A > 0)) return NAN;
  const double omega = std::sqrt(S * g) / A;
  const ForcedOscillator f = ForcedOscillator::from_inputs(rho_g, m_s, m_g, S, omega, g);
  if (!(f.omega0 < 0.5 * omega)) return f.omega0;  // outside the LFO window: the line is ω₀ itself
  return omega0_ode(f, 0.0).omega0;
}

/// ω₀ of the full pre-approximation equation (physics.md §7.3), started at its S-free
/// equilibrium; null when the interface reaches the plate (the model breaks down).
nlohmann::json full_equation_prediction(double rho_g, double m_s, double F, double S, double A, double g, bool corrected) {
  if (!(S > 0) || !(A > 0) || !(F > m_s)) return nullptr;
  FullEquation e;
  e.rho_g = rho_g, e.m_s = m_s, e.F = F, e.A = A, e.omega = std::sqrt(S * g) / A, e.g = g, e.sign_corrected = corrected;
  try {
    const OdePrediction p = omega0_ode(e);
    return p.completed ? num(p.omega0) : nlohmann::json(nullptr);
  } catch (const std::exception&) {
    return nullptr;  // the integration failed (a singular denominator): no prediction
  }
}

/// Writes the ensemble-averaged spectrum (and its log-binned smoothing) next to the runs.
void write_spectrum(const fs::path& path, const Spectrum& s, const Smoothed& sm, double omega) {
  std::ostringstream os;
  os.precision(10);
  os << "# omega [rad/t_g], omega/omega_drive, psd [d^2 t_g]; smoothed rows follow after a blank line\n";
  os << "omega,omega_over_drive,psd\n";
  for (std::size_t j = 0; j < s.omega.size(); ++j) os << s.omega[j] << ',' << s.omega[j] / omega << ',' << s.psd[j] << '\n';
  os << "\nomega,omega_over_drive,psd_smoothed\n";
  for (std::size_t j = 0; j < sm.omega.size(); ++j) os << sm.omega[j] << ',' << sm.omega[j] / omega << ',' << sm.psd[j] << '\n';
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp");
  {
    std::ofstream out(tmp);
    out << os.str();
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, path);
}

int cmd_fit(const std::vector<std::string>& dirs, double gamma, bool csv, bool json) {
  std::map<std::string, std::vector<RunData>> groups;
  std::vector<std::string> order;
  for (const auto& d : dirs) {
    RunData r = read_run(d);
    if (!groups.count(r.ensemble_key)) order.push_back(r.ensemble_key);
    groups[r.ensemble_key].push_back(std::move(r));
  }
  nlohmann::json out = nlohmann::json::array();
  for (const auto& key : order) {
    const auto& runs = groups[key];
    const RunData& r0 = runs.front();
    std::vector<Spectrum> spectra;
    std::vector<double> w0_runs, a0_runs;
    TwoPhase tp_sum{};
    std::vector<double> ms_sum;
    for (const RunData& r : runs) {
      spectra.push_back(power_spectrum(r.z_cm));
      w0_runs.push_back(find_peak(spectra.back(), r.omega).omega0);
      a0_runs.push_back(population_std(r.z_cm.values));  // A₀ = σ(z_cm), §6.4
      const TwoPhase tp = two_phase(r.two_phase_input());
      tp_sum.h_g += tp.h_g, tp_sum.rho_g += tp.rho_g, tp_sum.m_g += tp.m_g, tp_sum.h_g_floor += tp.h_g_floor;
      tp_sum.m_s_profile += tp.m_s_profile;
      if (ms_sum.empty()) ms_sum.assign(tp.m_s.size(), 0.0);
      for (std::size_t k = 0; k < tp.m_s.size() && k < ms_sum.size(); ++k) ms_sum[k] += tp.m_s[k];
    }
    const double R = static_cast<double>(runs.size());
    const Spectrum avg = average(spectra);
    const LfoPeak peak = find_peak(avg, r0.omega);
    double err = NAN;
    if (runs.size() > 1) {  // standard error of the per-run ω₀ (§6.2)
      const double m = mean(w0_runs);
      double s = 0;
      for (double w : w0_runs) s += (w - m) * (w - m);
      err = std::sqrt(s / (R - 1)) / std::sqrt(R);
    }
    const double h_g = tp_sum.h_g / R, rho_g = tp_sum.rho_g / R, m_g = tp_sum.m_g / R;
    std::vector<double> m_s;
    for (double v : ms_sum) m_s.push_back(v / R);
    const double wc = omega0_continuum(rho_g, m_s.at(0), r0.g);
    const double wt = omega0_thermodynamic(h_g, gamma, r0.g);
    const double wode = ode_prediction(rho_g, m_s.at(0), m_g, r0.strength, r0.amplitude, r0.g);
    nlohmann::json g;
    g["runs"] = runs.size();
    g["S"] = num(r0.strength);
    g["A"] = r0.amplitude;
    g["omega_f"] = r0.omega;
    g["omega0_unit"] = "rad/t_g";
    g["omega0_fft"] = num(peak.omega0);
    g["omega0_fft_error"] = num(err);
    g["omega0_fft_per_run"] = w0_runs;
    g["omega0_over_omega_f"] = num(peak.omega0 / r0.omega);
    g["f0"] = num(peak.omega0 / (2 * M_PI));
    g["omega0_fit"] = peak.fit_ok ? num(peak.fit_peak) : nlohmann::json(nullptr);
    g["I0"] = num(peak.I0);
    g["I0_log"] = num(peak.I0_log);
    g["plateau_ok"] = peak.plateau_ok;
    g["A0"] = num(mean(a0_runs));
    g["rho_g"] = rho_g;
    g["m_s"] = m_s.at(0);
    g["m_s_by_g_free"] = m_s;
    g["g_free"] = r0.g_free;
    g["m_s_profile"] = num(tp_sum.m_s_profile / R);
    g["h_g"] = h_g;
    g["h_g_floor"] = num(tp_sum.h_g_floor / R);
    g["m_g"] = m_g;
    g["gamma"] = gamma;
    g["omega0_continuum"] = wc;
    g["omega0_thermodynamic"] = wt;
    g["omega0_ode"] = num(wode);
    const double F = r0.n / (r0.lx * r0.ly);
    g["omega0_full_equation"] = full_equation_prediction(rho_g, m_s.at(0), F, r0.strength, r0.amplitude, r0.g, false);
    g["omega0_full_equation_corrected"] = full_equation_prediction(rho_g, m_s.at(0), F, r0.strength, r0.amplitude, r0.g, true);
    g["omega0_continuum_by_g_free"] = nlohmann::json::array();
    for (double ms : m_s) g["omega0_continuum_by_g_free"].push_back(omega0_continuum(rho_g, ms, r0.g));
    g["ratio_continuum"] = num(wc / peak.omega0);
    g["ratio_thermodynamic"] = num(wt / peak.omega0);
    g["ratio_ode"] = num(wode / peak.omega0);
    // The averaged spectrum: in the run folder (one run) or beside the ensemble's folders.
    const fs::path where = runs.size() == 1 ? fs::path(r0.dir) : fs::path(r0.dir).parent_path();
    write_spectrum(where / "spectrum.csv", avg, log_bin(avg, r0.omega), r0.omega);
    g["spectrum_file"] = (where / "spectrum.csv").string();
    out.push_back(g);
  }
  // Power laws ω₀(S) and A₀(S) across ensembles of one amplitude (physics.md §6.2: ω₀ in rad/t_g).
  nlohmann::json laws = nlohmann::json::array();
  std::map<double, std::vector<const nlohmann::json*>> by_A;
  for (const auto& g : out)
    if (!g["S"].is_null() && !g["omega0_fft"].is_null()) by_A[g["A"].get<double>()].push_back(&g);
  for (const auto& [A, gs] : by_A) {
    if (gs.size() < 3) continue;
    std::vector<double> S, w0, a0;
    for (const auto* g : gs) S.push_back((*g)["S"]), w0.push_back((*g)["omega0_fft"]), a0.push_back((*g)["A0"]);
    for (auto [name, y] : {std::pair{"omega0_fft", &w0}, std::pair{"A0", &a0}}) {
      const PowerLaw pl = fit_power_law(S, *y);
      laws.push_back({{"A", A}, {"quantity", name}, {"unit", std::string(name) == "A0" ? "d" : "rad/t_g"},
                      {"prefactor", pl.a}, {"exponent", pl.b}, {"exponent_low", pl.b_low}, {"exponent_high", pl.b_high},
                      {"confidence", pl.level}, {"r2", pl.r2}, {"points", pl.points}});
    }
  }
  if (json) {
    std::cout << (laws.empty() ? out : nlohmann::json{{"ensembles", out}, {"power_laws", laws}}).dump(2) << "\n";
    return kExitOk;
  }
  const char* cols[] = {"S", "A", "omega_f", "omega0_fft", "omega0_fft_error", "I0", "A0", "rho_g", "m_s", "h_g", "m_g",
                        "omega0_continuum", "omega0_thermodynamic", "omega0_ode", "ratio_continuum", "ratio_thermodynamic",
                        "ratio_ode"};
  if (csv) {
    for (std::size_t k = 0; k < std::size(cols); ++k) std::cout << (k ? "," : "") << cols[k];
    std::cout << ",runs\n";
    for (const auto& g : out) {
      for (std::size_t k = 0; k < std::size(cols); ++k) std::cout << (k ? "," : "") << (g[cols[k]].is_null() ? std::string("") : g[cols[k]].dump());
      std::cout << "," << g["runs"] << "\n";
    }
    return kExitOk;
  }
  for (const auto& g : out) {
    std::cout << "ensemble of " << g["runs"] << " run(s): S = " << fmt(g["S"].is_null() ? NAN : g["S"].get<double>())
              << ", A = " << fmt(g["A"].get<double>()) << ", omega_f = " << fmt(g["omega_f"].get<double>()) << " rad/t_g\n";
    auto val = [&](const char* k) { return g[k].is_null() ? NAN : g[k].get<double>(); };
    std::cout << "  omega0 (FFT peak)      = " << fmt(val("omega0_fft")) << " rad/t_g"
              << (g["omega0_fft_error"].is_null() ? std::string() : " ± " + fmt(val("omega0_fft_error")))
              << "   (omega0/omega_f = " << fmt(val("omega0_over_omega_f")) << ", oscillator fit " << fmt(val("omega0_fit"))
              << ")\n";
    std::cout << "  omega0 continuum       = " << fmt(val("omega0_continuum")) << " rad/t_g   (ratio to FFT "
              << fmt(val("ratio_continuum")) << ")   sqrt(g rho_g/m_s)\n";
    std::cout << "  omega0 thermodynamic   = " << fmt(val("omega0_thermodynamic")) << " rad/t_g   (ratio to FFT "
              << fmt(val("ratio_thermodynamic")) << ")   sqrt(gamma g/h_g), gamma = " << fmt(val("gamma")) << "\n";
    std::cout << "  omega0 forced-osc. ODE = " << fmt(val("omega0_ode")) << " rad/t_g   (ratio to FFT " << fmt(val("ratio_ode"))
              << ")\n";
    std::cout << "  I0 = " << fmt(val("I0")) << (g["plateau_ok"].get<bool>() ? "" : " (no low-frequency plateau)")
              << ", A0 = " << fmt(val("A0")) << " d; rho_g = " << fmt(val("rho_g")) << " d^-3, m_s = " << fmt(val("m_s"))
              << " d^-2, h_g = " << fmt(val("h_g")) << " d, m_g = " << fmt(val("m_g")) << " d^-2\n";
    std::cout << "  full equation (paper-literal / sign-corrected) = " << fmt(val("omega0_full_equation")) << " / "
              << fmt(val("omega0_full_equation_corrected")) << " rad/t_g\n";
    std::cout << "  spectrum: " << g["spectrum_file"].get<std::string>() << "\n";
  }
  for (const auto& l : laws)
    std::cout << "power law (A = " << fmt(l["A"].get<double>()) << "): " << l["quantity"].get<std::string>() << " = "
              << fmt(l["prefactor"].get<double>()) << " S^" << fmt(l["exponent"].get<double>()) << " ["
              << fmt(l["exponent_low"].get<double>()) << ", " << fmt(l["exponent_high"].get<double>()) << "] (95%), unit "
              << l["unit"].get<std::string>() << "\n";
  return kExitOk;
}

struct PredictOptions {
  double rho_g = NAN, m_s = NAN, h_g = NAN, m_g = NAN, S = NAN, A = NAN, gamma = 1.67, g = 1.0;
  std::string run;
  bool json = false;
};

int cmd_predict(PredictOptions o) {
  if (!o.run.empty()) {
    const RunData r = read_run(o.run);
    const TwoPhase tp = two_phase(r.two_phase_input());
    o.rho_g = tp.rho_g, o.m_s = tp.m_s.at(0), o.h_g = tp.h_g, o.m_g = tp.m_g, o.g = r.g;
    if (std::isnan(o.S)) o.S = r.strength;
    if (std::isnan(o.A)) o.A = r.amplitude;
  }
  for (auto [name, v] : {std::pair{"--rho-g", o.rho_g}, std::pair{"--m-s", o.m_s}, std::pair{"--h-g", o.h_g}})
    if (std::isnan(v)) throw InputError(std::string("missing ") + name + " (or give --run DIR)");
  if (std::isnan(o.S) != std::isnan(o.A)) throw InputError("give both --strength and --amplitude, or neither");
  if (std::isnan(o.m_g)) o.m_g = o.rho_g * o.h_g;  // m_g = h_g ρ_g (physics.md §6.6)
  nlohmann::json j;
  j["rho_g"] = o.rho_g, j["m_s"] = o.m_s, j["h_g"] = o.h_g, j["m_g"] = o.m_g, j["gamma"] = o.gamma;
  j["omega0_unit"] = "rad/t_g";
  j["omega0_continuum"] = omega0_continuum(o.rho_g, o.m_s, o.g);
  j["omega0_thermodynamic"] = omega0_thermodynamic(o.h_g, o.gamma, o.g);
  if (!std::isnan(o.S)) {
    if (!(o.S > 0) || !(o.A > 0)) throw InputError("--strength and --amplitude must be > 0");
    j["strength"] = o.S, j["amplitude"] = o.A;
    j["omega0_ode"] = num(ode_prediction(o.rho_g, o.m_s, o.m_g, o.S, o.A, o.g));
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "omega0_continuum = " << fmt(j["omega0_continuum"].get<double>()) << " rad/t_g\n";
    std::cout << "omega0_thermodynamic = " << fmt(j["omega0_thermodynamic"].get<double>()) << " rad/t_g\n";
    if (j.contains("omega0_ode")) std::cout << "omega0_ode = " << fmt(j["omega0_ode"].is_null() ? NAN : j["omega0_ode"].get<double>()) << " rad/t_g\n";
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lfo-model: LFO frequency from spectra and from the continuum and thermodynamic models"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lfo-model 0.1.0");

  std::vector<std::string> dirs;
  double gamma = 1.67;
  bool csv = false, json = false;
  auto* fit = app.add_subcommand("fit", "Group runs into ensembles and compare the FFT's omega0 with the models");
  fit->add_option("runs", dirs, "Run folders (lfo-sim run --out ...)")->required();
  fit->add_option("--gamma", gamma, "Adiabatic index of the thermodynamic model (paper: 1.67)")->check(CLI::PositiveNumber);
  fit->add_flag("--csv", csv, "Print CSV");
  fit->add_flag("--json", json, "Print JSON");

  PredictOptions po;
  auto* pred = app.add_subcommand("predict", "omega0 of both models (and of the forced-oscillator ODE) from given inputs");
  pred->add_option("--rho-g", po.rho_g, "Gas density rho_g [particles/d^3]")->check(CLI::PositiveNumber);
  pred->add_option("--m-s", po.m_s, "Solid mass m_s [particles/d^2]")->check(CLI::PositiveNumber);
  pred->add_option("--h-g", po.h_g, "Gas height h_g = <z_cm> [d]")->check(CLI::PositiveNumber);
  pred->add_option("--m-g", po.m_g, "Gas mass m_g [particles/d^2] (default rho_g h_g)")->check(CLI::PositiveNumber);
  pred->add_option("--strength", po.S, "Shaking strength S (with --amplitude: the ODE's omega0)")->check(CLI::PositiveNumber);
  pred->add_option("--amplitude", po.A, "Drive amplitude A [d]")->check(CLI::PositiveNumber);
  pred->add_option("--gamma", po.gamma, "Adiabatic index (paper: 1.67)")->check(CLI::PositiveNumber);
  pred->add_option("--run", po.run, "Take rho_g, m_s, h_g, m_g, S, A from a run folder");
  pred->add_flag("--json", po.json, "Print JSON");

  if (const auto stop = lfo::tools::parse_command_line(app, argc, argv, "lfo-model")) return *stop;
  try {
    if (fit->parsed()) return cmd_fit(dirs, gamma, csv, json);
    if (pred->parsed()) return cmd_predict(po);
  } catch (const InputError& e) {
    std::cerr << "lfo-model: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lfo-model: runtime error: " << e.what() << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}
