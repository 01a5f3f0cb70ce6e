// lfo's one result schema: the JSON form of what libmodel computes, for `lfo-model … --json`,
// summary.json's phase keys and the Python module alike (docs/file-formats.md, docs/python.md).
// The key names are a public contract: add, never rename.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lfo/model/ensemble.hpp"
#include "lfo/model/hydro.hpp"
#include "lfo/model/phase.hpp"
#include "lfo/model/run_data.hpp"

namespace lfo::model {

/// A finite number, or null.
nlohmann::json json_number(double x);

/// The phase indicators (docs/phase.md lists the keys).
nlohmann::json phase_indicators_json(const PhaseIndicators& i);
/// `phase`, `phase_rule`, `phase_indicators`, `rolls` (the keys of summary.json).
nlohmann::json phase_json(const PhaseResult& r);

/// read_run, and the run's collisional loss per time from its summary.json
/// (energy_budget.dissipation over sim_time), on which the dissipative time (forcing.hpp) rests.
RunData read_run_with_summary(const std::filesystem::path& dir);

/// One ensemble: every quantity with its `_error` (null: unknown), then the pieces.
nlohmann::json ensemble_json(const EnsembleAnalysis& a);

/// The hydrodynamic model's control parameters of a run (its resolved config). InputError for
/// what the model does not cover (g ≠ 1, wall collisions that differ from the grains').
hydro::Params hydro_params_of(const RunData& r);

/// The hydrodynamic model's keys of an ensemble (omega0_hydro, Q_hydro, z_cm_hydro,
/// phi_max_hydro, ratio_hydro_fit, hydro_note): a state the model does not cover is a note.
void add_hydro(nlohmann::json& ensemble, const RunData& first);

/// The ensemble-averaged spectrum and its log-binned smoothing as CSV (spectrum.csv's two blocks).
void write_spectrum_csv(const std::filesystem::path& path, const Spectrum& s, const Smoothed& sm, double omega);
/// The averaged Welch estimate with its 95% band per bin (spectrum_welch.csv).
void write_welch_csv(const std::filesystem::path& path, const Spectrum& s, double omega);

struct FitOptions {
  EnsembleOptions ensemble;
  bool hydro = true;           ///< the hydrodynamic model's keys at each ensemble's parameters
  bool write_spectra = true;   ///< spectrum.csv and spectrum_welch.csv beside each ensemble
};

/// `lfo-model fit --json`: runs grouped into ensembles (group_ensembles), each analysed
/// (analyse_ensemble) with its phase votes, a sweep's point and keys (`point_of[dir]`), the
/// hydrodynamic model and the spectra's files; and the power laws over the ensembles. Always
/// {"ensembles": [...], "power_laws": [...]}. `notes`: what could not be written.
nlohmann::json fit_json(const std::vector<RunData>& runs, const FitOptions& o,
                        const std::map<std::string, nlohmann::json>& point_of, std::vector<std::string>& notes);

/// `lfo-model predict --hydro --json`: the hydrodynamic model's prediction, its inputs, every
/// mode and the paper's models on its profile.
nlohmann::json hydro_json(const hydro::Prediction& r);

/// One row of `lfo-model phase --json`: the run's label with thresholds `t`, its folder and
/// control parameters. InputError for a run without the phase observer.
nlohmann::json phase_row_json(const RunData& r, const PhaseThresholds& t = {});

}  // namespace lfo::model
