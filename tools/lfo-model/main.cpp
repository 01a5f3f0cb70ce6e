// lfo-model: the LFO frequency from a run's spectrum beside the models' predictions (libmodel).
// Thin: parse, call libmodel, print. Exit codes: 0 success, 1 runtime failure, 2 bad input.
#include <CLI/CLI.hpp>
#include <gsl/gsl_cdf.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>
#include <sstream>
#include <string>
#include <vector>

#include "lfo/base/files.hpp"
#include "lfo/model/ensemble.hpp"
#include "lfo/model/fits.hpp"
#include "lfo/model/hydro.hpp"
#include "lfo/model/models.hpp"
#include "lfo/model/ode.hpp"
#include "lfo/model/phase.hpp"
#include "lfo/model/run_data.hpp"
#include "lfo/model/spectrum.hpp"
#include "lfo/model/twophase.hpp"

#include "../common/command_line.hpp"
#include "lfo/model/results_json.hpp"
#include "lfo/run/sweep.hpp"

namespace {

namespace fs = std::filesystem;
using namespace lfo::model;

constexpr int kExitOk = 0, kExitRuntime = 1, kExitBadInput = 2;

nlohmann::json num(double x) { return json_number(x); }
std::string fmt(double x) {
  if (!std::isfinite(x)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", x);
  return b;
}

nlohmann::json num(const std::optional<double>& x) { return x ? num(*x) : nlohmann::json(nullptr); }

struct FitCommand {
  EnsembleOptions ensemble;
  std::string resampling = "jackknife";
  bool csv = false, json = false, no_spectrum = false, no_hydro = false;
};

/// A sweep folder stands for its finished runs, an ensemble folder for its finished members
/// (lfo::run::expand_run_folders); a note on stderr says which were left out, and why.
std::vector<std::string> expand_sweeps(const std::vector<std::string>& dirs, std::map<std::string, nlohmann::json>& point_of) {
  std::vector<std::string> notes;
  std::vector<std::string> out = lfo::run::expand_run_folders(dirs, point_of, notes);
  for (const auto& n : notes) std::cerr << "lfo-model: note: " << n << "\n";
  return out;
}

int cmd_fit(const std::vector<std::string>& given, FitCommand o) {
  o.ensemble.resampling = o.resampling == "bootstrap" ? Resampling::bootstrap : Resampling::jackknife;
  std::map<std::string, nlohmann::json> point_of;
  const std::vector<std::string> dirs = expand_sweeps(given, point_of);
  std::vector<RunData> runs;
  for (const auto& d : dirs) runs.push_back(read_run_with_summary(d));
  lfo::model::FitOptions fo;
  fo.ensemble = o.ensemble, fo.hydro = !o.no_hydro, fo.write_spectra = !o.no_spectrum;
  std::vector<std::string> notes;
  const nlohmann::json result = fit_json(runs, fo, point_of, notes);
  for (const auto& n : notes) std::cerr << "lfo-model: note: " << n << "\n";
  if (o.json) {  // always {"ensembles": [...], "power_laws": [...]} (docs/file-formats.md)
    std::cout << result.dump(2) << "\n";
    return kExitOk;
  }
  const nlohmann::json& out = result["ensembles"];
  const nlohmann::json& laws = result["power_laws"];
  const char* cols[] = {"S", "A", "omega_f", "omega0_fft", "omega0_fft_error", "omega0_fit", "omega0_fit_error", "omega0_acf",
                        "omega0_acf_error", "tau_acf", "Q_fit", "Q_acf", "I0", "A0", "rho_g", "m_s", "h_g", "m_g", "h_cushion",
                        "omega0_continuum", "omega0_thermodynamic", "omega0_cushion", "omega0_ode", "ratio_continuum",
                        "ratio_thermodynamic", "ratio_ode", "ratio_continuum_fit", "ratio_thermodynamic_fit",
                        "ratio_cushion_fit", "gamma_eff", "m_g_over_m_s", "h_offset", "phase"};
  if (o.csv) {
    // A sweep's table leads with its point and swept keys (one column each).
    std::vector<std::string> swept;
    for (const auto& g : out)
      if (g.contains("sweep_keys"))
        for (const auto& [k, v] : g["sweep_keys"].items())
          if (std::find(swept.begin(), swept.end(), k) == swept.end()) swept.push_back(k);
    if (!swept.empty()) std::cout << "point,";
    for (const auto& k : swept) std::cout << k << ",";
    for (std::size_t k = 0; k < std::size(cols); ++k) std::cout << (k ? "," : "") << cols[k];
    std::cout << ",runs,lfo_resolved\n";
    for (const auto& g : out) {
      if (!swept.empty()) std::cout << g.value("point", "") << ",";
      for (const auto& k : swept)
        std::cout << (g.contains("sweep_keys") && g["sweep_keys"].contains(k) ? g["sweep_keys"][k].dump() : std::string()) << ",";
      for (std::size_t k = 0; k < std::size(cols); ++k) std::cout << (k ? "," : "") << (g[cols[k]].is_null() ? std::string("") : g[cols[k]].dump());
      std::cout << "," << g["runs"] << "," << g["lfo_resolved"] << "\n";
    }
    return kExitOk;
  }
  for (const auto& g : out) {
    auto val = [&](const std::string& k) { return g[k].is_null() ? NAN : g[k].get<double>(); };
    auto pm = [&](const std::string& k) {
      return fmt(val(k)) + (g.contains(k + "_error") && !g[k + "_error"].is_null() ? " ± " + fmt(val(k + "_error")) : std::string(" (error unknown)"));
    };
    const std::string source = g["error_source"].get<std::string>();
    const std::string errors = source == "runs"     ? g["resampling"].get<std::string>() + " over the runs"
                               : source == "blocks" ? "jackknife over " + g["error_blocks"].dump() + " blocks of one run (not ensemble errors)"
                                                    : "unknown";
    std::cout << "ensemble of " << g["runs"] << " run(s): S = " << fmt(val("S")) << ", A = " << fmt(val("A"))
              << ", omega_f = " << fmt(val("omega_f")) << " rad/t_g; errors: " << errors << "\n";
    std::cout << "  LFO " << (g["lfo_resolved"].get<bool>() ? "resolved" : "NOT resolved") << ": "
              << g["lfo_test"]["why"].get<std::string>() << "\n";
    std::cout << "  omega0 fit of the spectrum = " << pm("omega0_fit") << " rad/t_g   (Q = " << fmt(val("Q_fit"))
              << "; omega0/omega_f = " << fmt(val("omega0_fit") / val("omega_f")) << ")\n";
    std::cout << "  omega0 autocorrelation     = " << pm("omega0_acf") << " rad/t_g   (tau = " << fmt(val("tau_acf"))
              << " t_g, Q = " << fmt(val("Q_acf")) << ")\n";
    std::cout << "  omega0 argmax of spectrum  = " << pm("omega0_fft") << " rad/t_g   (log bin "
              << fmt(val("omega0_fft_bin_width")) << (g["fft_fit_disagree"].get<bool>() ? "; differs from the fit by more than a bin" : "")
              << ")\n";
    std::cout << "  continuum     sqrt(g rho_g/m_s)   = " << fmt(val("omega0_continuum")) << " rad/t_g   ratio to fit "
              << fmt(val("ratio_continuum_fit")) << ", to argmax " << fmt(val("ratio_continuum")) << "\n";
    std::cout << "  thermodynamic sqrt(gamma g/h_g)   = " << fmt(val("omega0_thermodynamic")) << " rad/t_g   ratio to fit "
              << fmt(val("ratio_thermodynamic_fit")) << ", to argmax " << fmt(val("ratio_thermodynamic")) << "\n";
    std::cout << "  cushion [PROPOSAL] sqrt(gamma g/h_cushion) = " << fmt(val("omega0_cushion")) << " rad/t_g   ratio to fit "
              << fmt(val("ratio_cushion_fit")) << "   (h_cushion = " << pm("h_cushion") << " d)\n";
    if (g.contains("omega0_hydro") && g["omega0_hydro"].is_number())
      std::cout << "  hydrodynamic [PROPOSAL] from (A, S, F, e) alone = " << fmt(val("omega0_hydro")) << " rad/t_g   ratio to fit "
                << fmt(val("ratio_hydro_fit")) << "   (Q = " << fmt(val("Q_hydro")) << ", z_cm = " << fmt(val("z_cm_hydro")) << " d)\n";
    else if (g.contains("hydro_note") && !g["hydro_note"].get<std::string>().empty())
      std::cout << "  hydrodynamic [PROPOSAL] n/a: " << g["hydro_note"].get<std::string>() << "\n";
    std::cout << "  forced-oscillator ODE = " << fmt(val("omega0_ode")) << "; full equation (paper-literal / sign-corrected) = "
              << fmt(val("omega0_full_equation")) << " / " << fmt(val("omega0_full_equation_corrected")) << " rad/t_g\n";
    for (const char* k : {"omega0_full_equation", "omega0_full_equation_corrected"})
      if (g[k].is_null() && !g[std::string(k) + "_note"].get<std::string>().empty())
        std::cout << "    " << k << " n/a: " << g[std::string(k) + "_note"].get<std::string>() << "\n";
    std::cout << "  diagnostics: gamma_eff = omega0^2 h_g/g = " << pm("gamma_eff") << ", m_g/m_s = " << pm("m_g_over_m_s")
              << " (both = gamma = " << fmt(val("gamma")) << " if the paper's models hold), h_offset = " << pm("h_offset") << " d\n";
    std::cout << "  I0 = " << fmt(val("I0")) << (g["plateau_ok"].get<bool>() ? "" : " (no low-frequency plateau)")
              << ", A0 = " << pm("A0") << " d; rho_g = " << fmt(val("rho_g")) << " d^-3, m_s = " << fmt(val("m_s"))
              << " d^-2, h_g = " << pm("h_g") << " d, m_g = " << fmt(val("m_g")) << " d^-2\n";
    for (const auto& w : g["warnings"]) std::cout << "  note: " << w.get<std::string>() << "\n";
    if (!g["spectrum_file"].is_null())
      std::cout << "  spectrum: " << g["spectrum_file"].get<std::string>() << " (periodogram), " << g["spectrum_welch_file"].get<std::string>()
                << " (Welch, " << g["welch"]["segments"] << " segments of " << fmt(g["welch"]["segment_t_g"].get<double>()) << " t_g, "
                << fmt(g["welch"]["dof"].get<double>()) << " dof per bin)\n";
  }
  for (const auto& l : laws)
    std::cout << "power law (A = " << fmt(l["A"].get<double>()) << ", " << fmt(l["lx"].get<double>()) << " x "
              << fmt(l["ly"].get<double>()) << "): " << l["quantity"].get<std::string>() << " = "
              << fmt(l["prefactor"].get<double>()) << " S^" << fmt(l["exponent"].get<double>()) << " ["
              << fmt(l["exponent_low"].get<double>()) << ", " << fmt(l["exponent_high"].get<double>()) << "] (95%), unit "
              << l["unit"].get<std::string>() << "\n";
  return kExitOk;
}

struct HeatFluxOptions {
  bool csv = false, json = false;
  int half_width = 4;
};

/// The measured profiles of an ensemble's runs on the heat-flux grid, averaged over the runs (n, q
/// and the sinks plainly, T weighted by n): what local_check compares kinetic theory with.
hydro::MeasuredProfile measured_profile(const std::vector<const RunData*>& rs) {
  hydro::MeasuredProfile m;
  const RunData& r0 = *rs.front();
  const double bin = r0.heat_flux.z.size() > 1 ? r0.heat_flux.z[1] - r0.heat_flux.z[0] : 0.25;
  auto key = [bin](double z) { return std::lround(z / bin - 0.5); };
  std::map<long, std::array<double, 6>> sum;  // n, nT, q_kin, q_coll, sink, runs
  for (const RunData* r : rs) {
    if (!r->heat_flux.present)
      throw InputError(r->dir.string() + ": no /profiles/heat_flux (run it with --set output.heat_flux=true)");
    std::map<long, std::pair<double, double>> lab;
    for (std::size_t k = 0; k < r->lab.z.size(); ++k) lab[key(r->lab.z[k])] = {r->lab.n[k], r->lab.T[k]};
    const RunData::HeatFlux& h = r->heat_flux;
    for (std::size_t k = 0; k < h.z.size(); ++k) {
      auto& s = sum[key(h.z[k])];
      const auto it = lab.find(key(h.z[k]));
      const double n = it == lab.end() ? 0.0 : it->second.first, T = it == lab.end() ? 0.0 : it->second.second;
      s[0] += n, s[1] += std::isfinite(T) ? n * T : 0.0, s[2] += h.kinetic[k], s[3] += h.collisional[k], s[4] += h.sink[k], s[5] += 1;
    }
  }
  const double R = static_cast<double>(rs.size());
  for (const auto& [k, s] : sum) {
    m.z.push_back((static_cast<double>(k) + 0.5) * bin);
    m.n.push_back(s[0] / R);
    m.T.push_back(s[0] > 0 ? s[1] / s[0] : NAN);
    m.q_kinetic.push_back(s[2] / R), m.q_collisional.push_back(s[3] / R), m.sink.push_back(s[4] / R);
  }
  return m;
}

/// lfo-model heat-flux: kinetic theory's heat flux and loss on each ensemble's measured profiles,
/// beside the measured ones (hydro::local_check; docs/model.md "The heat flux, plane by plane").
int cmd_heat_flux(const std::vector<std::string>& given, const HeatFluxOptions& o) {
  std::map<std::string, nlohmann::json> point_of;
  std::vector<RunData> runs;
  for (const auto& d : expand_sweeps(given, point_of)) runs.push_back(read_run_with_summary(d));
  nlohmann::json out = nlohmann::json::array();
  for (const auto& members : group_ensembles(runs)) {
    std::vector<const RunData*> rs;
    for (std::size_t i : members) rs.push_back(&runs[i]);
    const hydro::LocalCheck c = hydro::local_check(hydro_params_of(*rs.front()), measured_profile(rs), o.half_width);
    nlohmann::json j;
    j["dirs"] = nlohmann::json::array();
    for (const RunData* r : rs) j["dirs"].push_back(r->dir.string());
    j["runs"] = rs.size(), j["S"] = num(rs.front()->strength), j["A"] = num(rs.front()->amplitude), j["e_eff"] = c.e_eff;
    j["unit_flux"] = "m/t_g^3", j["unit_sink"] = "m/(d t_g^3)";
    if (const auto it = point_of.find(rs.front()->dir.string()); it != point_of.end()) j.update(it->second);  // a sweep's point and keys
    const std::pair<const char*, const std::vector<double>*> cols[] = {
        {"z", &c.z}, {"n", &c.n}, {"phi", &c.phi}, {"T", &c.T}, {"q_measured", &c.q_measured}, {"q_kinetic", &c.q_kinetic},
        {"q_collisional", &c.q_collisional}, {"q_fourier", &c.q_fourier}, {"q_kappa", &c.q_kappa}, {"q_mu", &c.q_mu},
        {"sink_measured", &c.sink_measured}, {"sink_model", &c.sink_model}, {"knudsen", &c.knudsen}, {"p_weight", &c.p_weight}, {"p_eos", &c.p_eos}};
    for (const auto& [name, v] : cols) {
      j[name] = nlohmann::json::array();
      for (double x : *v) j[name].push_back(num(x));
    }
    out.push_back(j);
  }
  if (o.json) {
    std::cout << out.dump(1) << "\n";
    return kExitOk;
  }
  const char* names[] = {"z", "n", "phi", "T", "q_measured", "q_kinetic", "q_collisional", "q_fourier", "q_kappa", "q_mu", "sink_measured", "sink_model", "knudsen",
                         "p_weight", "p_eos"};
  for (const auto& j : out) {
    if (o.csv) {
      for (std::size_t c = 0; c < std::size(names); ++c) std::cout << (c ? "," : "") << names[c];
      std::cout << "\n";
    } else {
      std::cout << j["dirs"][0].get<std::string>() << (j["runs"].get<std::size_t>() > 1 ? " (and the ensemble's other runs)" : "") << ": S = "
                << fmt(j["S"].get<double>()) << ", e_eff = " << fmt(j["e_eff"].get<double>()) << "; fluxes in m/t_g^3, every 1 d\n"
                << "       z        phi          T   q_measured    q_fourier   ratio   sink_meas  sink_model   Knudsen   p_weight   p_eos/p\n";
    }
    for (std::size_t k = 0; k < j["z"].size(); ++k) {
      auto v = [&](const char* key) { return j[key][k].is_null() ? NAN : j[key][k].get<double>(); };
      if (o.csv) {
        for (std::size_t c = 0; c < std::size(names); ++c) std::cout << (c ? "," : "") << (j[names[c]][k].is_null() ? "" : j[names[c]][k].dump());
        std::cout << "\n";
      } else if (std::lround(v("z") * 4) % 4 == 2 && v("n") >= 1e-3) {  // bins centred on whole d + 1/2 … once a diameter
        std::printf("%8.2f %10.4f %10.4g %12.5g %12.5g %7.3f %11.4g %11.4g %9.3g %10.4g %9.3f\n", v("z"), v("phi"), v("T"), v("q_measured"), v("q_fourier"),
                    v("q_fourier") / v("q_measured"), v("sink_measured"), v("sink_model"), v("knudsen"), v("p_weight"), v("p_eos") / v("p_weight"));
      }
    }
  }
  return kExitOk;
}

struct PhaseOptions {
  std::vector<std::string> sets;  ///< NAME=VALUE thresholds
  bool csv = false, json = false;
};

PhaseThresholds parse_thresholds(const std::vector<std::string>& sets) {
  PhaseThresholds t;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InputError("--set '" + s.substr(0, 40) + "': allowed NAME=VALUE (docs/phase.md lists the names)");
    const std::string name = s.substr(0, eq), value = s.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v))
      throw InputError("--set " + name.substr(0, 40) + "=" + value.substr(0, 40) + ": allowed a finite number");
    t.set(name, v);
  }
  return t;
}

/// The phase label of each run (physics.md §8; docs/phase.md).
int cmd_phase(const std::vector<std::string>& given, const PhaseOptions& o) {
  const PhaseThresholds t = parse_thresholds(o.sets);
  std::map<std::string, nlohmann::json> point_of;
  const std::vector<std::string> dirs = expand_sweeps(given, point_of);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& d : dirs) {
    const RunData r = read_run(d);
    nlohmann::json j = phase_row_json(r, t);
    if (const auto it = point_of.find(d); it != point_of.end()) j.update(it->second);
    out.push_back(j);
  }
  const char* cols[] = {"phi_max", "z_max", "phi_bot", "phi_bot_max", "bed_doubling", "density_inversion", "lift", "inhomogeneity", "mean_flow",
                        "rolls", "persistent_windows", "c2", "c2_2t", "c2_flight", "x_mode", "x_mode_share", "kurtosis", "kurtosis_all"};
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else if (o.csv) {
    std::cout << "dir,point,S,A,gamma,lx,ly,seed,phase";
    for (const char* c : cols) std::cout << "," << c;
    std::cout << "\n";
    for (const auto& j : out) {
      auto cell = [](const nlohmann::json& v) { return v.is_null() ? std::string() : v.is_string() ? v.get<std::string>() : v.dump(); };
      std::cout << j["dir"].get<std::string>() << "," << j.value("point", "") << "," << cell(j["S"]) << "," << cell(j["A"]) << ","
                << cell(j["gamma"]) << "," << j["lx"] << "," << j["ly"] << "," << j["seed"] << "," << j["phase"].get<std::string>();
      for (const char* c : cols) std::cout << "," << cell(j["phase_indicators"][c]);
      std::cout << "\n";
    }
  } else {
    for (const auto& j : out) {
      const auto& i = j["phase_indicators"];
      auto v = [&](const char* k) { return i[k].is_null() ? std::string("n/a") : fmt(i[k].get<double>()); };
      std::cout << j["dir"].get<std::string>() << ": " << j["phase"].get<std::string>() << "   (S = " << fmt(j["S"].is_null() ? NAN : j["S"].get<double>())
                << ", Gamma = " << fmt(j["gamma"].is_null() ? NAN : j["gamma"].get<double>()) << ", l_x = " << fmt(j["lx"].get<double>()) << ")\n"
                << "  phi_max = " << v("phi_max") << " at z' = " << v("z_max") << ", phi_bot = " << v("phi_bot") << ", phi_bot_max = " << v("phi_bot_max")
                << ", DI = " << v("density_inversion") << ", lift = " << v("lift") << ", bed period doubling = " << v("bed_doubling") << "\n"
                << "  H = " << v("inhomogeneity") << ", K_mf = " << v("mean_flow") << ", R = " << i["rolls"] << " (" << i["persistent_windows"]
                << " consecutive convective windows), C2 = " << v("c2") << ", x-mode " << i["x_mode"] << " (share " << v("x_mode_share")
                << "), kurtosis = " << v("kurtosis") << "\n  rule: " << j["phase_rule"].get<std::string>() << "\n";
    }
  }
  return kExitOk;
}

struct PredictOptions {
  double rho_g = NAN, m_s = NAN, h_g = NAN, m_g = NAN, S = NAN, A = NAN, gamma = 1.67, g = 1.0, h_cushion = NAN, omega0 = NAN;
  std::string run;
  bool json = false;
  // --hydro: the hydrodynamic model from the control parameters (lfo::model::hydro)
  bool hydro = false, ring_down = false, no_mu = false, periodic = false;
  double filling = 12.0, restitution = 0.95, beta0 = 0.95, friction = 0.1, lx = 5.0, ly = 5.0, e_eff = 0.0;
  int cells = 240, mode_cells = 120;
  std::string drive = "biparabolic", profile;
  bool control_given = false;  ///< a control parameter of --hydro was given on the command line
};


/// The steady profile as CSV (one row per cell), written atomically.
void write_hydro_profile(const std::string& path, const hydro::Steady& s) {
  std::ostringstream os;
  os.precision(10);
  os << "z,m,n,phi,T,p,q_below\n";
  for (std::size_t i = 0; i < s.T.size(); ++i)
    os << s.z_cell[i] << "," << s.m_cell[i] << "," << s.n[i] << "," << s.phi[i] << "," << s.T[i] << "," << s.p[i] << "," << s.q_face[i] << "\n";
  lfo::base::write_file_atomic(path, os.str());
}

/// lfo-model predict --hydro: ω₀, Q, ⟨z_cm⟩, φ_max and the paper's models on the hydrodynamic
/// profile, from the control parameters alone (no run folder).
int cmd_predict_hydro(const PredictOptions& o) {
  if (!o.run.empty() && o.control_given)
    throw InputError("--hydro --run takes the control parameters from the run's config: drop --amplitude, --strength, --filling, "
                     "--restitution, --beta0, --friction, --drive, --lx, --ly and --periodic, or drop --run");
  if (o.run.empty() && (std::isnan(o.S) || std::isnan(o.A))) throw InputError("--hydro needs --strength S and --amplitude A (or --run DIR)");
  if (!o.profile.empty()) {  // bad before any work: the folder must be there
    const fs::path folder = fs::absolute(o.profile).parent_path();
    if (!fs::is_directory(folder)) throw InputError("--profile " + o.profile + ": no folder " + folder.string() + " to write it in");
  }
  hydro::Params p;
  if (!o.run.empty()) {  // a run, an ensemble or a sweep folder: its (first) run's parameters
    std::map<std::string, nlohmann::json> point_of;
    const std::vector<std::string> dirs = expand_sweeps({o.run}, point_of);
    p = hydro_params_of(read_run(dirs.front()));
  } else {
    p.amplitude = o.A, p.strength = o.S, p.filling = o.filling, p.restitution = o.restitution, p.beta0 = o.beta0;
    p.friction = o.friction, p.lx = o.lx, p.ly = o.ly, p.side_walls = !o.periodic;
    p.drive = o.drive == "sine" ? hydro::Drive::sine : hydro::Drive::biparabolic;
  }
  p.restitution_effective = o.e_eff, p.density_gradient_flux = !o.no_mu, p.cells = o.cells, p.mode_cells = o.mode_cells;
  const hydro::Prediction r = hydro::predict(p);
  nlohmann::json j = hydro_json(r);
  if (o.ring_down) {
    hydro::Params q = p;
    q.cells = p.mode_cells;
    const hydro::RingDown rd = hydro::ring_down(q, r.mode_steady, r.modes.lfo.omega_d);
    j["omega0_ring_down"] = rd.omega0, j["Q_ring_down"] = rd.Q;
  }
  if (!o.profile.empty()) write_hydro_profile(o.profile, r.steady), j["profile_file"] = o.profile;
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  const hydro::Steady& s = r.steady;
  std::cout << "hydrodynamic model (docs/model.md \"Hydrodynamic model\"), A = " << fmt(p.amplitude) << ", S = " << fmt(p.strength)
            << ", F = " << fmt(p.filling) << ", e = " << fmt(p.restitution) << " (e_eff = " << fmt(s.e_eff) << ")\n"
            << "  omega0_hydro = " << fmt(r.modes.lfo.omega0) << " rad/t_g, Q_hydro = " << fmt(r.modes.lfo.Q)
            << " (the least-damped oscillatory mode; " << fmt(100 * r.modes.lfo.cluster_share) << "% of its motion in the cluster)\n";
  if (j.contains("omega0_ring_down"))
    std::cout << "  ring-down (CVODE): omega0 = " << fmt(j["omega0_ring_down"].get<double>()) << " rad/t_g, Q = " << fmt(j["Q_ring_down"].get<double>()) << "\n";
  std::cout << "  z_cm_hydro = " << fmt(s.z_cm) << " d, phi_max_hydro = " << fmt(s.phi_max) << " at z = " << fmt(s.z_phi_max)
            << " d, T at the floor = " << fmt(s.T_floor) << "\n"
            << "  the paper's models on this profile: continuum " << (r.omega0_continuum > 0 ? fmt(r.omega0_continuum) : std::string("n/a (no solid mass above z_cm)"))
            << ", thermodynamic " << fmt(r.omega0_thermodynamic) << ", cushion "
            << (r.omega0_cushion > 0 ? fmt(r.omega0_cushion) : std::string("n/a (no cushion edge under the cluster)")) << " rad/t_g\n";
  if (!o.profile.empty()) std::cout << "  profile: " << o.profile << "\n";
  return kExitOk;
}

/// The models from given inputs, or from a run folder (--run: the measured inputs, the fitted
/// ω₀ and every diagnostic; an input given explicitly overrides the measured one).
int cmd_predict(PredictOptions o) {
  if (o.hydro) return cmd_predict_hydro(o);
  nlohmann::json j;
  if (!o.run.empty()) {
    // A run folder, or an ensemble folder: its finished members as one ensemble.
    std::map<std::string, nlohmann::json> point_of;
    std::vector<RunData> members;
    for (const auto& d : expand_sweeps({o.run}, point_of)) members.push_back(read_run_with_summary(d));
    if (group_ensembles(members).size() != 1)
      throw InputError("--run " + o.run + ": its runs are not one ensemble (their configs differ beyond the seed); give one run or one ensemble");
    std::vector<const RunData*> rs;
    for (const auto& m : members) rs.push_back(&m);
    const RunData& r = members.front();
    EnsembleOptions eo;
    eo.gamma = o.gamma;
    const EnsembleAnalysis a = analyse_ensemble(rs, eo);
    auto take = [&](double& x, const char* key) {
      if (std::isnan(x)) x = a.value(key);
    };
    take(o.rho_g, "rho_g"), take(o.m_s, "m_s"), take(o.h_g, "h_g"), take(o.m_g, "m_g"), take(o.h_cushion, "h_cushion");
    take(o.omega0, "omega0_fit");
    if (std::isnan(o.S)) o.S = r.strength;
    if (std::isnan(o.A)) o.A = r.amplitude;
    o.g = r.g;
    j["run"] = o.run;
    j["runs"] = members.size();
    for (const char* k : {"omega0_fft", "omega0_fit", "omega0_acf", "tau_acf", "Q_fit", "Q_acf"}) j[k] = num(a.value(k));
    j["omega0_fit_error"] = num(a.at("omega0_fit").error);
    j["error_source"] = a.error_source;
    j["lfo_resolved"] = a.lfo_resolved;
    j["warnings"] = a.warnings;
  }
  for (auto [name, v] : {std::pair{"--rho-g", o.rho_g}, std::pair{"--m-s", o.m_s}, std::pair{"--h-g", o.h_g}})
    if (std::isnan(v)) throw InputError(std::string("missing ") + name + " (or give --run DIR)");
  if (std::isnan(o.S) != std::isnan(o.A)) throw InputError("give both --strength and --amplitude, or neither");
  if (std::isnan(o.m_g)) o.m_g = o.rho_g * o.h_g;  // m_g = h_g ρ_g (physics.md §6.6)
  j["rho_g"] = o.rho_g, j["m_s"] = o.m_s, j["h_g"] = o.h_g, j["m_g"] = o.m_g, j["gamma"] = o.gamma;
  j["omega0_unit"] = "rad/t_g";
  j["omega0_continuum"] = omega0_continuum(o.rho_g, o.m_s, o.g);
  j["omega0_thermodynamic"] = omega0_thermodynamic(o.h_g, o.gamma, o.g);
  j["m_g_over_m_s"] = o.m_g / o.m_s;
  if (!std::isnan(o.h_cushion)) j["h_cushion"] = o.h_cushion, j["omega0_cushion"] = omega0_cushion(o.h_cushion, o.gamma, o.g);
  if (!std::isnan(o.S)) {
    j["strength"] = o.S, j["amplitude"] = o.A;
    j["omega0_ode"] = num(omega0_forced_oscillator(o.rho_g, o.m_s, o.m_g, o.S, o.A, o.g));
  }
  if (!std::isnan(o.omega0)) {  // the diagnostics against a measured ω₀ (docs/model.md)
    j["omega0_measured"] = o.omega0;
    j["gamma_eff"] = o.omega0 * o.omega0 * o.h_g / o.g;
    j["h_offset"] = o.h_g - o.gamma * o.g / (o.omega0 * o.omega0);
    for (const char* m : {"continuum", "thermodynamic", "cushion", "ode"}) {
      const std::string k = std::string("omega0_") + m;
      if (j.contains(k) && j[k].is_number()) j[std::string("ratio_") + m + "_fit"] = j[k].get<double>() / o.omega0;
    }
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  for (const auto& [k, v] : j.items())
    if (v.is_number())
      std::cout << k << " = " << fmt(v.get<double>()) << (k.rfind("omega0", 0) == 0 ? " rad/t_g" : "") << "\n";
  if (j.contains("warnings"))
    for (const auto& w : j["warnings"]) std::cout << "note: " << w.get<std::string>() << "\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lfo-model: LFO frequency from spectra and from the continuum and thermodynamic models"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lfo-model " LFO_VERSION);

  std::vector<std::string> dirs;
  FitCommand fo;
  auto* fit = app.add_subcommand("fit", "Group runs into ensembles: omega0 (fit, autocorrelation, argmax) with errors beside every model");
  fit->add_option("runs", dirs, "Run folders (lfo-sim run --out ...), ensemble members, or sweep folders (lfo-sim sweep --out ...)")->required();
  fit->add_option("--gamma", fo.ensemble.gamma, "Adiabatic index of the thermodynamic and cushion models (paper: 1.67)")
      ->check(lfo::tools::finite_positive());
  fit->add_option("--resample", fo.resampling, "Errors by resampling the runs: jackknife (default) or bootstrap")
      ->check(CLI::IsMember({"jackknife", "bootstrap"}));
  fit->add_option("--bootstrap-samples", fo.ensemble.bootstrap_samples, "Bootstrap resamples (default 200)")->check(CLI::Range(20, 100000));
  fit->add_option("--bootstrap-seed", fo.ensemble.bootstrap_seed, "Seed of the bootstrap's resampling (default 1)");
  fit->add_option("--cushion-fractions", fo.ensemble.cushion_fractions,
                  "Fractions f of the cushion edge (physics.md §7.5), the first primary (default 0.5,0.4,0.6)")
      ->delimiter(',')->check(lfo::tools::finite_in(0.01, 0.99));
  fit->add_option("--window-fraction", fo.ensemble.fit.window_fraction,
                  "The spectral fit uses the peak region down to this fraction of the maximum (default 0.25)")
      ->check(lfo::tools::finite_in(0.01, 0.99));
  fit->add_flag("--no-spectrum", fo.no_spectrum, "Do not write spectrum.csv");
  fit->add_flag("--no-hydro", fo.no_hydro, "Do not evaluate the hydrodynamic model (omega0_hydro, ratio_hydro_fit) at each ensemble's parameters");
  fit->add_flag("--csv", fo.csv, "Print CSV");
  fit->add_flag("--json", fo.json, "Print JSON");

  PredictOptions po;
  auto* pred = app.add_subcommand("predict", "omega0 of both models (and of the forced-oscillator ODE) from given inputs");
  pred->add_option("--rho-g", po.rho_g, "Gas density rho_g [particles/d^3]")->check(lfo::tools::finite_positive());
  pred->add_option("--m-s", po.m_s, "Solid mass m_s [particles/d^2]")->check(lfo::tools::finite_positive());
  pred->add_option("--h-g", po.h_g, "Gas height h_g = <z_cm> [d]")->check(lfo::tools::finite_positive());
  pred->add_option("--m-g", po.m_g, "Gas mass m_g [particles/d^2] (default rho_g h_g)")->check(lfo::tools::finite_positive());
  pred->add_option("--strength", po.S, "Shaking strength S (with --amplitude: the ODE's omega0)")->check(lfo::tools::finite_positive());
  pred->add_option("--amplitude", po.A, "Drive amplitude A [d]")->check(lfo::tools::finite_positive());
  pred->add_option("--gamma", po.gamma, "Adiabatic index (paper: 1.67)")->check(lfo::tools::finite_positive());
  pred->add_option("--h-cushion", po.h_cushion, "Cushion height h_cushion [d] (physics.md §7.5 [PROPOSAL]): omega0_cushion")
      ->check(lfo::tools::finite_positive());
  pred->add_option("--omega0", po.omega0, "A measured omega0 [rad/t_g]: the diagnostics gamma_eff, h_offset and the ratios")
      ->check(lfo::tools::finite_positive());
  pred->add_option("--run", po.run, "Take every input from a run folder, and its fitted omega0 (explicit inputs override)");
  pred->add_flag("--json", po.json, "Print JSON");
  pred->add_flag("--hydro", po.hydro, "The hydrodynamic model (docs/model.md): omega0, Q, <z_cm>, phi_max from --amplitude, --strength, --filling, ... alone (or from --run DIR's config)");
  pred->add_option("--filling", po.filling, "--hydro: filling F = N/(l_x l_y) (default 12)")->check(lfo::tools::finite_positive());
  pred->add_option("--restitution", po.restitution, "--hydro: normal restitution e_n in (0, 1] (default 0.95)");
  pred->add_option("--beta0", po.beta0, "--hydro: tangential restitution beta0 in [-1, 1] (default 0.95)");
  pred->add_option("--friction", po.friction, "--hydro: Coulomb friction mu >= 0 (default 0.1)");
  pred->add_option("--drive", po.drive, "--hydro: biparabolic (default) or sine")->check(CLI::IsMember({"biparabolic", "sine"}));
  pred->add_option("--lx", po.lx, "--hydro: box l_x [d] (default 5)")->check(lfo::tools::finite_positive());
  pred->add_option("--ly", po.ly, "--hydro: box l_y [d] (default 5)")->check(lfo::tools::finite_positive());
  pred->add_flag("--periodic", po.periodic, "--hydro: periodic sides (no side-wall dissipation)");
  pred->add_option("--e-eff", po.e_eff, "--hydro: effective restitution (default: from Walton's rule [PROPOSAL])");
  pred->add_flag("--no-mu", po.no_mu, "--hydro: drop the density-gradient heat flux mu dn/dz");
  pred->add_option("--cells", po.cells, "--hydro: cells of the steady profile (default 240)")->check(CLI::Range(16, 20000));
  pred->add_option("--mode-cells", po.mode_cells, "--hydro: cells of the eigen-analysis (default 120)")->check(CLI::Range(16, 2000));
  pred->add_flag("--ring-down", po.ring_down, "--hydro: also integrate the equations (CVODE) from a kick and fit the ring-down");
  pred->add_option("--profile", po.profile, "--hydro: write the steady profile (z, m, n, phi, T, p, q) as CSV");

  HeatFluxOptions hfo;
  std::vector<std::string> hf_dirs;
  auto* heat = app.add_subcommand("heat-flux", "Kinetic theory's heat flux and loss on a run's measured profiles, beside the measured ones (runs with output.heat_flux)");
  heat->add_option("runs", hf_dirs, "Run, ensemble or sweep folders (each ensemble averaged)")->required();
  heat->add_option("--half-width", hfo.half_width, "Bins either side of the gradients' least-squares slopes (default 4: ±1 d at the default bin)")->check(CLI::Range(1, 50));
  heat->add_flag("--csv", hfo.csv, "Print CSV (every bin)");
  heat->add_flag("--json", hfo.json, "Print JSON");

  PhaseOptions pho;
  std::vector<std::string> phase_dirs;
  auto* phase = app.add_subcommand("phase", "Label each run's state (bouncing bed, bursts, undulations, Leidenfrost, convection, gas) from its indicators");
  phase->add_option("runs", phase_dirs, "Run folders or sweep folders")->required();
  phase->add_option("--set", pho.sets, "A classifier threshold: --set NAME=VALUE (repeatable; docs/phase.md)")->take_all()->allow_extra_args(false);
  phase->add_flag("--csv", pho.csv, "Print CSV (one row per run)");
  phase->add_flag("--json", pho.json, "Print JSON");

  if (const auto stop = lfo::tools::parse_command_line(app, argc, argv, "lfo-model")) return *stop;
  try {
    if (fit->parsed()) return cmd_fit(dirs, fo);
    if (pred->parsed()) {
      for (const char* k : {"--amplitude", "--strength", "--filling", "--restitution", "--beta0", "--friction", "--drive", "--lx", "--ly", "--periodic"})
        po.control_given = po.control_given || pred->count(k) > 0;
      return cmd_predict(po);
    }
    if (phase->parsed()) return cmd_phase(phase_dirs, pho);
    if (heat->parsed()) return cmd_heat_flux(hf_dirs, hfo);
  } catch (const lfo::Error& e) {  // a folder, a file or a flag: bad input
    std::cerr << "lfo-model: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lfo-model: runtime error: " << lfo::one_line(e.what()) << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}
