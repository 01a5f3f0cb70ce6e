// _lfo: the compiled half of `import lfo` (pybind11). Thin: every call goes to lfo::run,
// lfo::sim or lfo::model, the engine runs with the GIL released, Ctrl-C is seen every 0.1 s on
// the caller's thread (a checkpoint, then KeyboardInterrupt), and results cross as the libraries'
// one JSON schema (results_json.hpp) or as numpy arrays. python/lfo/__init__.py is the public face.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <thread>

#include "h5_tree.hpp"
#include "lfo/base/error.hpp"
#include "lfo/model/ensemble.hpp"
#include "lfo/model/hydro.hpp"
#include "lfo/model/models.hpp"
#include "lfo/model/results_json.hpp"
#include "lfo/model/run_data.hpp"
#include "lfo/model/spectrum.hpp"
#include "lfo/run/runner.hpp"
#include "lfo/run/sweep.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/config_schema.hpp"
#include "lfo/sim/io/run_folder.hpp"
#include "lfo/sim/lattice.hpp"
#include "lfo/sim/simulation.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using lfo::sim::Params;

namespace {

// ---------------------------------------------------------------------------------------------
// Values across the boundary
// ---------------------------------------------------------------------------------------------
/// JSON → Python through the json module: doubles round-trip exactly (both sides print and read
/// the shortest exact form), null → None.
py::object to_py(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// A Python value as a config value: bool, int, float (numpy scalars too), str, or a sequence of numbers.
lfo::sim::ConfigValue config_value(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v) || py::isinstance(v, py::module_::import("numpy").attr("bool_"))) return v.cast<bool>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance(v, py::module_::import("numbers").attr("Integral"))) return v.cast<std::int64_t>();
  if (py::isinstance(v, py::module_::import("numbers").attr("Real"))) return v.cast<double>();
  if (py::isinstance<py::sequence>(v) || py::hasattr(v, "__array__")) {
    std::vector<double> out;
    for (const py::handle& x : py::iter(v)) {
      if (!py::isinstance(x, py::module_::import("numbers").attr("Real")) || py::isinstance<py::bool_>(x))
        throw py::type_error(key + ": allowed a list of numbers, got an element of type " + std::string(py::str(x.get_type().attr("__name__"))));
      out.push_back(x.cast<double>());
    }
    return out;
  }
  throw py::type_error(key + ": allowed a number, a bool, a string or a list of numbers, got " +
                       std::string(py::str(v.get_type().attr("__name__"))));
}

py::object config_value_py(const lfo::sim::ConfigValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

// ---------------------------------------------------------------------------------------------
// Running with the GIL released
// ---------------------------------------------------------------------------------------------
py::dict progress_dict(const lfo::run::Progress& p) {
  py::dict d;
  d["runs"] = p.runs, d["done"] = p.done, d["fraction"] = p.fraction, d["events"] = p.events, d["elapsed"] = p.elapsed;
  d["events_per_second"] = p.events_per_second(), d["eta"] = p.eta(), d["t"] = p.t, d["t_end"] = p.t_end, d["period"] = p.period;
  return d;
}

/// The caller's-thread side of a run with the GIL released (lfo::run's progress callback): with
/// the GIL taken for the moment, Python's signal handlers run and `progress(dict)` is called; an
/// exception from either (Ctrl-C's KeyboardInterrupt) sets `stop` and is kept to be raised once
/// the runs have checkpointed and returned.
struct PythonPoll {
  const py::object& progress;
  std::atomic<bool>& stop;
  std::optional<py::error_already_set> pending;

  lfo::run::ProgressFn callback() {
    return [this](const lfo::run::Progress& p) {
      py::gil_scoped_acquire gil;
      if (pending) return;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (!progress.is_none()) progress(progress_dict(p));
      } catch (py::error_already_set& e) {
        pending.emplace(std::move(e));
        stop = true;
      }
    };
  }
  void rethrow() {
    if (pending) throw std::move(*pending);
  }
};

/// Runs the jobs with the GIL released. Every 0.1 s, on this (the caller's) thread: Python's
/// signal handlers run (Ctrl-C: the jobs checkpoint and stop, then KeyboardInterrupt is raised)
/// and `progress(dict)` is called. A job that failed raises lfo.RunError (lfo.CheckpointError for
/// a checkpoint that cannot be used) naming its folder; otherwise the summaries (summary.json's
/// content and the run's "dir"), in job order.
py::list run_jobs(lfo::run::Jobs& jobs, int threads, const py::object& progress, const std::vector<std::size_t>& chain_of = {}) {
  if (threads < 1) throw py::value_error("jobs: allowed an integer ≥ 1, got " + std::to_string(threads));
  std::atomic<bool> stop{false};
  PythonPoll poll{progress, stop, std::nullopt};
  {
    py::gil_scoped_release nogil;
    lfo::run::run_jobs(jobs, threads, stop, poll.callback(), chain_of, 0.1);
  }
  poll.rethrow();
  py::list out;
  for (const auto& j : jobs) {
    if (j->result() == lfo::run::Outcome::finished) {
      py::object summary = to_py(j->summary);
      summary["dir"] = j->dir.string();
      out.append(summary);
      continue;
    }
    const std::string msg = j->dir.string() + ": " + j->error;
    const char* cls = j->result() == lfo::run::Outcome::bad_input ? "CheckpointError" : "RunError";
    PyErr_SetString(py::module_::import("lfo._errors").attr(cls).ptr(), msg.c_str());
    throw py::error_already_set();
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Sweeps
// ---------------------------------------------------------------------------------------------
struct Sweep {
  std::shared_ptr<const lfo::run::SweepSpec> spec;
};

struct SweepPlan {
  std::shared_ptr<const lfo::run::SweepSpec> spec;
  fs::path root;
  lfo::run::SweepPlan plan;
  bool done = false;
};

py::dict point_dict(const lfo::run::SweepSpec& spec, const lfo::run::SweepPoint& p) {
  py::dict d;
  d["name"] = p.name;
  py::dict keys;
  for (const auto& [k, v] : p.keys) keys[py::str(k)] = to_py(nlohmann::json::parse(v, nullptr, false).is_discarded() ? nlohmann::json(v) : nlohmann::json::parse(v));
  d["keys"] = keys;
  if (p.walk_step >= 0) {
    d["walk_step"] = p.walk_step, d["walk_leg"] = p.walk_leg;
    d["continues"] = p.previous >= 0 ? py::object(py::str(spec.points[static_cast<std::size_t>(p.previous)].name)) : py::object(py::none());
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// An interactive simulation
// ---------------------------------------------------------------------------------------------
class PySimulation {
 public:
  explicit PySimulation(const Params& p) : params_(p) {
    lfo::run::check_starting_state(p);
    sim_ = std::make_unique<lfo::sim::Simulation>(p, lfo::sim::io::starting_state(p));
  }
  /// Advances to time t with the GIL released, seeing Ctrl-C every 0.1 s (the simulation stops at
  /// a consistent time before t, then KeyboardInterrupt).
  void advance_to(double t) {
    if (!std::isfinite(t)) throw py::value_error("advance_to: allowed a finite time [t_g], got " + std::to_string(t));
    if (t < sim_->time()) throw py::value_error("advance_to: t = " + std::to_string(t) + " is before the simulation's time " + std::to_string(sim_->time()));
    std::atomic<bool> stop{false}, finished{false};
    std::exception_ptr failure;
    std::optional<py::error_already_set> pending;
    {
      py::gil_scoped_release nogil;
      std::thread worker([&] {
        try {
          sim_->advance_to(t, &stop);
        } catch (...) {
          failure = std::current_exception();
        }
        finished = true;
      });
      while (!finished.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        if (finished.load()) break;
        if (++polls_ % 20 != 0) continue;
        py::gil_scoped_acquire gil;
        if (!pending && PyErr_CheckSignals() != 0) {
          pending.emplace();
          stop = true;
        }
      }
      worker.join();
    }
    if (failure) std::rethrow_exception(failure);
    if (pending) throw std::move(*pending);
  }
  void run_periods(double n) {
    if (!(params_.derived.period > 0)) throw py::value_error("run_periods: the box is not driven (drive.shape = \"none\"): use advance_to(t)");
    if (!std::isfinite(n) || n < 0) throw py::value_error("run_periods: allowed a finite number ≥ 0 of periods");
    advance_to(sim_->time() + n * params_.derived.period);
  }
  /// (N, 3) array of a per-particle vector at time(), read-only.
  template <class F>
  py::array_t<double> per_particle(F f) const {
    const std::size_t n = sim_->size();
    py::array_t<double> a({n, std::size_t{3}});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < n; ++i) {
      const lfo::sim::Vec3 v = f(i);
      m(i, 0) = v.x, m(i, 1) = v.y, m(i, 2) = v.z;
    }
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }
  const lfo::sim::Simulation& sim() const { return *sim_; }
  const Params& params() const { return params_; }

 private:
  Params params_;
  std::unique_ptr<lfo::sim::Simulation> sim_;
  std::size_t polls_ = 0;
};

py::dict statistics_dict(const lfo::sim::Statistics& s) {
  py::dict d;
  d["events"] = s.events, d["collisions"] = s.collisions(), d["pair_collisions"] = s.pair_collisions;
  d["floor_collisions"] = s.floor_collisions, d["side_wall_collisions"] = s.side_wall_collisions, d["tc_elastic"] = s.tc_elastic;
  d["sliding"] = s.sliding, d["max_overlap"] = s.max_overlap, d["floor_impulse"] = s.floor_impulse, d["side_impulse"] = s.side_impulse;
  d["energy_initial"] = s.energy.initial, d["wall_work"] = s.energy.wall_work, d["dissipation"] = s.energy.dissipation;
  return d;
}

// ---------------------------------------------------------------------------------------------
// Analysis
// ---------------------------------------------------------------------------------------------
/// The notes of expand_run_folders that name runs left out, as UserWarnings (a note that every
/// member was used is not worth a warning).
void warn_left_out(const std::vector<std::string>& notes) {
  for (const auto& n : notes)
    if (n.find("left out") != std::string::npos)
      if (PyErr_WarnEx(PyExc_UserWarning, n.c_str(), 2) != 0) throw py::error_already_set();
}

std::vector<lfo::model::RunData> load_runs(const std::vector<std::string>& dirs, std::map<std::string, nlohmann::json>& point_of) {
  std::vector<std::string> notes;
  const std::vector<std::string> runs = lfo::run::expand_run_folders(dirs, point_of, notes);
  warn_left_out(notes);
  std::vector<lfo::model::RunData> out;
  for (const auto& d : runs) out.push_back(lfo::model::read_run_with_summary(d));
  return out;
}

lfo::model::EnsembleOptions ensemble_options(double gamma, const std::string& resample, std::size_t bootstrap_samples, std::uint64_t seed) {
  lfo::model::EnsembleOptions o;
  if (!(gamma > 0) || !std::isfinite(gamma)) throw py::value_error("gamma: allowed a finite number > 0, got " + std::to_string(gamma));
  if (resample != "jackknife" && resample != "bootstrap") throw py::value_error("resample: allowed 'jackknife' or 'bootstrap', got '" + resample + "'");
  if (bootstrap_samples < 20 || bootstrap_samples > 100000) throw py::value_error("bootstrap_samples: allowed 20 … 100000");
  o.gamma = gamma, o.resampling = resample == "bootstrap" ? lfo::model::Resampling::bootstrap : lfo::model::Resampling::jackknife;
  o.bootstrap_samples = bootstrap_samples, o.bootstrap_seed = seed;
  return o;
}

py::array_t<double> array(const std::vector<double>& v) { return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data()); }

/// The spectrum dict of one analysed spectrum: raw periodogram, its log-binned smoothing, and
/// the fitted oscillator P_L ω_n⁴/((ω_n² − ω²)² + γ²ω²) on the raw grid (NaN when the fit failed).
py::dict spectrum_dict(const lfo::model::Spectrum& s, const lfo::model::Smoothed& sm, const lfo::model::OscillatorFit& f, double omega_f) {
  py::dict d;
  d["omega"] = array(s.omega), d["psd"] = array(s.psd), d["dof"] = s.dof;
  d["omega_smoothed"] = array(sm.omega), d["psd_smoothed"] = array(sm.psd);
  std::vector<double> fit(s.omega.size(), NAN);
  if (f.ok)
    for (std::size_t j = 0; j < s.omega.size(); ++j) {
      const double w = s.omega[j], wn2 = f.omega_n * f.omega_n;
      fit[j] = f.PL * wn2 * wn2 / ((wn2 - w * w) * (wn2 - w * w) + f.gamma * f.gamma * w * w);
    }
  d["psd_fit"] = array(fit);
  d["fit"] = py::dict(py::arg("omega_n") = f.omega_n, py::arg("gamma") = f.gamma, py::arg("PL") = f.PL, py::arg("peak") = f.peak,
                      py::arg("Q") = f.Q, py::arg("window") = py::make_tuple(f.window_lo, f.window_hi), py::arg("points") = f.points,
                      py::arg("ok") = f.ok);
  d["omega_f"] = omega_f;
  return d;
}

const char* kind_class(lfo::ErrorKind k) {
  switch (k) {
    case lfo::ErrorKind::configuration: return "ConfigError";
    case lfo::ErrorKind::checkpoint: return "CheckpointError";
    case lfo::ErrorKind::input: return "InputError";
    case lfo::ErrorKind::sweep_spec: return "SweepSpecError";
  }
  return "Error";
}

}  // namespace

PYBIND11_MODULE(_lfo, m) {
  m.doc() = "The compiled core of lfo (use `import lfo`).";
  m.attr("__version__") = LFO_VERSION;
  lfo::base::h5::silence_errors();

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lfo::Error& e) {
      PyErr_SetString(py::module_::import("lfo._errors").attr(kind_class(e.kind())).ptr(), e.what());
    } catch (const std::filesystem::filesystem_error& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  // --- configs --------------------------------------------------------------------------------
  py::class_<Params>(m, "Params")
      .def("__copy__", [](const Params& p) { return Params(p); });
  m.def("config_copy", [](const Params& p) { return Params(p); });
  m.def("config_default", [](const std::vector<std::string>& sets) { return lfo::sim::default_config(sets); }, py::arg("sets") = std::vector<std::string>{});
  m.def("config_empty", [](const std::vector<std::string>& sets) { return lfo::sim::parse_config("", sets, "empty config"); }, py::arg("sets") = std::vector<std::string>{});
  m.def("config_load", [](const fs::path& path, const std::vector<std::string>& sets) {
    if (!fs::exists(path)) throw py::error_already_set((PyErr_SetFromErrnoWithFilename(PyExc_FileNotFoundError, path.c_str()), py::error_already_set()));
    return lfo::sim::load_config(path, sets);
  }, py::arg("path"), py::arg("sets") = std::vector<std::string>{});
  m.def("config_parse", [](const std::string& text, const std::vector<std::string>& sets) { return lfo::sim::parse_config(text, sets, "toml text"); },
        py::arg("text"), py::arg("sets") = std::vector<std::string>{});
  m.def("config_get", [](const Params& p, const std::string& key) { return config_value_py(lfo::sim::get_key(p, key)); });
  m.def("config_set", [](const Params& p, const std::string& key, const py::object& v) { return lfo::sim::with_key(p, key, config_value(key, v)); });
  m.def("config_set_many", [](const Params& p, const std::vector<std::pair<std::string, py::object>>& kv) {
    std::vector<std::pair<std::string, lfo::sim::ConfigValue>> values;
    for (const auto& [k, v] : kv) values.emplace_back(k, config_value(k, v));
    return lfo::sim::with_keys(p, values);
  });
  m.def("config_toml", [](const Params& p) { return lfo::sim::to_toml(p); });
  m.def("config_dict", [](const Params& p) { return to_py(lfo::sim::to_json(p)); });
  m.def("config_derived", [](const Params& p) {
    lfo::sim::check_time_resolution(p);
    return to_py(lfo::sim::derived_json(p));
  });
  m.def("config_ensemble_key", [](const Params& p) { return lfo::sim::ensemble_key(p); });
  m.def("config_keys", [] { return std::vector<std::string>(lfo::sim::config_keys().begin(), lfo::sim::config_keys().end()); });
  m.def("schema", [] { return to_py(lfo::sim::config_schema_json()); });
  m.def("is_key", [](const std::string& k) { return lfo::sim::is_config_key(k); });

  // --- runs -----------------------------------------------------------------------------------
  m.def("run", [](const Params& base, const fs::path& out, const std::vector<std::int64_t>& seeds, int jobs, bool force, const py::object& progress) {
    if (out.empty()) throw py::value_error("out: the folder name is empty");
    lfo::sim::check_time_resolution(base);
    lfo::run::check_starting_state(base);
    std::vector<Params> members;
    if (seeds.empty()) members.push_back(base);
    for (std::int64_t s : seeds) {
      if (s < 0) throw py::value_error("seeds: allowed integers ≥ 0, got " + std::to_string(s));
      members.push_back(lfo::sim::with_key(base, "init.seed", s));
    }
    std::vector<std::int64_t> sorted = seeds;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) throw py::value_error("seeds: a seed is given twice (one realisation, one folder)");
    lfo::run::Jobs js = lfo::run::plan_run(out, members, seeds, force);
    return run_jobs(js, std::min<int>(jobs, static_cast<int>(js.size())), progress);
  }, py::arg("params"), py::arg("out"), py::arg("seeds"), py::arg("jobs"), py::arg("force"), py::arg("progress"));
  m.def("resume", [](const fs::path& dir, int jobs, const py::object& progress) {
    lfo::run::Jobs js = lfo::run::plan_resume(dir);
    return run_jobs(js, std::min<int>(jobs, static_cast<int>(js.size())), progress);
  });
  m.def("sweep_status", [](const fs::path& root) { return to_py(lfo::run::to_json(lfo::run::sweep_status(root))); });
  m.def("folder_status", [](const fs::path& d) { return std::string(lfo::run::to_string(lfo::run::folder_status(d))); });
  m.def("ensemble_members", &lfo::run::ensemble_members);
  m.def("parse_seeds", [](const std::string& s) { return lfo::run::parse_seeds(s, "seeds"); });

  // --- sweeps ---------------------------------------------------------------------------------
  py::class_<Sweep>(m, "SweepSpec")
      .def(py::init([](const fs::path& file) {
        if (!fs::exists(file)) throw py::error_already_set((PyErr_SetFromErrnoWithFilename(PyExc_FileNotFoundError, file.c_str()), py::error_already_set()));
        return Sweep{std::make_shared<const lfo::run::SweepSpec>(lfo::run::read_sweep_spec(file))};
      }))
      .def_property_readonly("path", [](const Sweep& s) { return s.spec->path; })
      .def_property_readonly("hash", [](const Sweep& s) { return s.spec->hash; })
      .def_property_readonly("seeds", [](const Sweep& s) { return s.spec->seeds; })
      .def_property_readonly("swept", [](const Sweep& s) { return s.spec->swept; })
      .def_property_readonly("walk_key", [](const Sweep& s) { return s.spec->walk_key.empty() ? py::object(py::none()) : py::object(py::str(s.spec->walk_key)); })
      .def_property_readonly("points", [](const Sweep& s) {
        py::list l;
        for (const auto& p : s.spec->points) l.append(point_dict(*s.spec, p));
        return l;
      })
      .def("runs", [](const Sweep& s, const fs::path& root, const std::string& shard) {
        const lfo::run::Shard sh = lfo::run::parse_shard(shard);
        const bool walk = !s.spec->walk_key.empty();
        py::list l;
        for (const auto& r : lfo::run::resolve_sweep(*s.spec, root)) {
          if (!sh.mine(r.shard_unit(walk))) continue;
          py::dict d;
          d["dir"] = (root / r.dir).string(), d["point"] = r.point->name, d["seed"] = r.seed, d["unit"] = r.unit, d["chain"] = r.chain;
          d["keys"] = point_dict(*s.spec, *r.point)["keys"];
          d["status"] = std::string(lfo::run::to_string(lfo::run::folder_status(root / r.dir)));
          l.append(d);
        }
        return l;
      }, py::arg("out"), py::arg("shard") = "")
      .def("run_dynamic", [](const Sweep& s, const fs::path& root, int jobs, bool force, const py::object& progress) {
        if (root.empty()) throw py::value_error("out: the sweep's folder name is empty");
        if (jobs < 1) throw py::value_error("jobs: allowed an integer ≥ 1, got " + std::to_string(jobs));
        const std::vector<lfo::run::SweepRun> runs = lfo::run::resolve_sweep(*s.spec, root);
        std::atomic<bool> stop{false};
        PythonPoll poll{progress, stop, std::nullopt};
        std::vector<std::pair<std::string, std::string>> log;  // (dir, event): gathered on the workers (one at a time), returned
        lfo::run::DynamicSweep r;
        {
          py::gil_scoped_release nogil;
          r = lfo::run::run_sweep_dynamic(
              *s.spec, runs, root, jobs, force, stop,
              [&](const lfo::run::RunEvent& e) { log.emplace_back(e.dir.string(), std::string(lfo::run::to_string(e.kind))); },
              poll.callback());
        }
        lfo::run::write_manifest(root, *s.spec);
        poll.rethrow();
        py::dict d;
        d["runs"] = r.runs, d["ran"] = r.ran, d["finished"] = r.finished, d["skipped_finished"] = r.skipped_finished;
        d["skipped_locked"] = r.skipped_locked, d["status"] = r.status, d["log"] = log;
        return d;
      }, py::arg("out"), py::arg("jobs"), py::arg("force"), py::arg("progress"))
      .def("plan", [](const Sweep& s, const fs::path& root, const std::string& shard, bool force) {
        if (root.empty()) throw py::value_error("out: the sweep's folder name is empty");
        const lfo::run::Shard sh = lfo::run::parse_shard(shard);
        const std::vector<lfo::run::SweepRun> runs = lfo::run::resolve_sweep(*s.spec, root);
        auto p = std::make_unique<SweepPlan>();
        p->spec = s.spec, p->root = root;
        lfo::run::claim_sweep_folder(*s.spec, root, force);
        p->plan = lfo::run::plan_sweep(*s.spec, runs, root, sh, force);
        return p;
      }, py::arg("out"), py::arg("shard") = "", py::arg("force") = false);

  py::class_<SweepPlan>(m, "SweepPlan")
      .def_property_readonly("out", [](const SweepPlan& p) { return p.root; })
      .def_property_readonly("jobs", [](const SweepPlan& p) {
        std::vector<std::string> d;
        for (const auto& j : p.plan.jobs) d.push_back(j->dir.string());
        return d;
      })
      .def_property_readonly("runs", [](const SweepPlan& p) { return p.plan.runs; })
      .def_property_readonly("skipped", [](const SweepPlan& p) { return p.plan.skipped; })
      .def_property_readonly("others", [](const SweepPlan& p) { return p.plan.others; })
      .def("run", [](SweepPlan& p, int jobs, const py::object& progress) {
        if (p.done) throw py::value_error("this plan has run: plan the sweep again (finished runs are skipped)");
        p.done = true;
        py::list out;
        try {
          if (!p.plan.jobs.empty())
            out = run_jobs(p.plan.jobs, std::min<int>(jobs, static_cast<int>(p.plan.jobs.size())), progress, p.plan.chain_of);
        } catch (...) {
          lfo::run::write_manifest(p.root, *p.spec);
          p.plan.jobs.clear();  // the folders' locks go
          throw;
        }
        lfo::run::write_manifest(p.root, *p.spec);
        p.plan.jobs.clear();
        return out;
      }, py::arg("jobs"), py::arg("progress"))
      .def("release", [](SweepPlan& p) { p.plan.jobs.clear(), p.done = true; });

  // --- reading runs ---------------------------------------------------------------------------
  m.def("read_h5", [](const fs::path& dir) {
    (void)lfo::model::read_run(dir);  // a folder that is not a run: lfo.InputError naming what is missing
    return lfo::python::read_h5_tree(dir / "run.h5");
  });
  m.def("read_json", [](const fs::path& file) {
    std::ifstream in(file);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) throw lfo::model::InputError(file.string() + ": not JSON");
    return to_py(j);
  });

  // --- analysis -------------------------------------------------------------------------------
  m.def("fit", [](const std::vector<std::string>& dirs, double gamma, const std::string& resample, std::size_t samples, std::uint64_t seed,
                  bool hydro, bool write_spectra) {
    if (dirs.empty()) throw py::value_error("fit: no run folder given");
    std::map<std::string, nlohmann::json> point_of;
    const std::vector<lfo::model::RunData> runs = load_runs(dirs, point_of);
    lfo::model::FitOptions o;
    o.ensemble = ensemble_options(gamma, resample, samples, seed), o.hydro = hydro, o.write_spectra = write_spectra;
    std::vector<std::string> notes;
    nlohmann::json r;
    {
      py::gil_scoped_release nogil;
      r = lfo::model::fit_json(runs, o, point_of, notes);
    }
    for (const auto& n : notes)
      if (PyErr_WarnEx(PyExc_UserWarning, n.c_str(), 2) != 0) throw py::error_already_set();
    return to_py(r);
  });
  m.def("spectrum_runs", [](const std::vector<std::string>& dirs, double gamma) {
    if (dirs.empty()) throw py::value_error("spectrum: no run folder given");
    std::map<std::string, nlohmann::json> point_of;
    const std::vector<lfo::model::RunData> runs = load_runs(dirs, point_of);
    if (lfo::model::group_ensembles(runs).size() != 1)
      throw lfo::model::InputError("spectrum: the runs are not one ensemble (their configs differ beyond the seed); give one run or one ensemble");
    std::vector<const lfo::model::RunData*> rs;
    for (const auto& r : runs) rs.push_back(&r);
    lfo::model::EnsembleOptions o = ensemble_options(gamma, "jackknife", 200, 1);
    o.integrate_odes = false;
    std::optional<lfo::model::EnsembleAnalysis> a;
    {
      py::gil_scoped_release nogil;
      a.emplace(lfo::model::analyse_ensemble(rs, o));
    }
    py::dict d = spectrum_dict(a->spectrum, a->smoothed, a->fit, a->omega_f);
    d["welch"] = py::dict(py::arg("omega") = array(a->welch.omega), py::arg("psd") = array(a->welch.psd), py::arg("dof") = a->welch.dof,
                          py::arg("segments") = a->welch.segments);
    const nlohmann::json e = lfo::model::ensemble_json(*a);
    for (const char* k : {"omega0_fft", "omega0_fit", "omega0_acf", "omega0_continuum", "omega0_thermodynamic", "omega0_cushion", "lfo_resolved"})
      d[k] = to_py(e.value(k, nlohmann::json()));
    d["runs"] = rs.size();
    return d;
  });
  m.def("spectrum_series", [](py::array_t<double, py::array::c_style | py::array::forcecast> z, double dt, double omega_drive) {
    if (z.ndim() != 1) throw py::value_error("spectrum: z must be one-dimensional, got " + std::to_string(z.ndim()) + " dimensions");
    if (z.size() < 16) throw py::value_error("spectrum: z needs at least 16 samples, got " + std::to_string(z.size()));
    if (!(dt > 0) || !std::isfinite(dt)) throw py::value_error("spectrum: dt: allowed a finite number > 0");
    if (!(omega_drive > 0) || !std::isfinite(omega_drive)) throw py::value_error("spectrum: omega_drive: allowed a finite number > 0");
    lfo::model::TimeSeries ts;
    ts.values.assign(z.data(), z.data() + z.size()), ts.dt = dt;
    for (double x : ts.values)
      if (!std::isfinite(x)) throw py::value_error("spectrum: z holds a NaN or an infinity");
    const lfo::model::Spectrum s = lfo::model::power_spectrum(ts);
    const lfo::model::LfoPeak peak = lfo::model::find_peak(s, omega_drive);
    py::dict d = spectrum_dict(s, lfo::model::log_bin(s, omega_drive), peak.fit, omega_drive);
    d["omega0_fft"] = peak.omega0, d["I0"] = peak.I0;
    return d;
  });
  m.def("predict_hydro", [](const py::dict& kw) {
    lfo::model::hydro::Params p;
    auto get = [&](const char* k, double& x) {
      if (kw.contains(k)) x = kw[k].cast<double>();
    };
    get("amplitude", p.amplitude), get("strength", p.strength), get("filling", p.filling), get("restitution", p.restitution);
    get("beta0", p.beta0), get("friction", p.friction), get("lx", p.lx), get("ly", p.ly), get("e_eff", p.restitution_effective);
    if (kw.contains("periodic")) p.side_walls = !kw["periodic"].cast<bool>();
    if (kw.contains("drive")) {
      const std::string d = kw["drive"].cast<std::string>();
      if (d != "sine" && d != "biparabolic") throw py::value_error("drive: allowed 'biparabolic' or 'sine', got '" + d + "'");
      p.drive = d == "sine" ? lfo::model::hydro::Drive::sine : lfo::model::hydro::Drive::biparabolic;
    }
    if (kw.contains("cells")) p.cells = kw["cells"].cast<int>();
    nlohmann::json j;
    {
      py::gil_scoped_release nogil;
      j = lfo::model::hydro_json(lfo::model::hydro::predict(p));
    }
    return to_py(j);
  });
  m.def("hydro_params_of_run", [](const fs::path& dir) {
    const lfo::model::hydro::Params p = lfo::model::hydro_params_of(lfo::model::read_run(dir));
    py::dict d;
    d["amplitude"] = p.amplitude, d["strength"] = p.strength, d["filling"] = p.filling, d["restitution"] = p.restitution;
    d["beta0"] = p.beta0, d["friction"] = p.friction, d["lx"] = p.lx, d["ly"] = p.ly, d["periodic"] = !p.side_walls;
    d["drive"] = p.drive == lfo::model::hydro::Drive::sine ? "sine" : "biparabolic";
    return d;
  });
  m.def("omega0_continuum", &lfo::model::omega0_continuum, py::arg("rho_g"), py::arg("m_s"), py::arg("g") = 1.0);
  m.def("omega0_thermodynamic", &lfo::model::omega0_thermodynamic, py::arg("h_g"), py::arg("gamma") = 1.67, py::arg("g") = 1.0);
  m.def("omega0_cushion", &lfo::model::omega0_cushion, py::arg("h_cushion"), py::arg("gamma") = 1.67, py::arg("g") = 1.0);
  m.def("phase", [](const std::vector<std::string>& dirs, const std::map<std::string, double>& thresholds) {
    lfo::model::PhaseThresholds t;
    for (const auto& [k, v] : thresholds) t.set(k, v);
    std::map<std::string, nlohmann::json> point_of;
    std::vector<std::string> notes;
    const std::vector<std::string> runs = lfo::run::expand_run_folders(dirs, point_of, notes);
    warn_left_out(notes);
    nlohmann::json out = nlohmann::json::array();
    for (const auto& d : runs) {
      nlohmann::json j = lfo::model::phase_row_json(lfo::model::read_run(d), t);
      if (const auto it = point_of.find(d); it != point_of.end()) j.update(it->second);
      out.push_back(j);
    }
    return to_py(out);
  });

  // --- an interactive simulation ---------------------------------------------------------------
  py::class_<PySimulation>(m, "Simulation")
      .def(py::init<const Params&>())
      .def("advance_to", &PySimulation::advance_to, py::arg("t"))
      .def("run_periods", &PySimulation::run_periods, py::arg("n"))
      .def_property_readonly("time", [](const PySimulation& s) { return s.sim().time(); })
      .def_property_readonly("n", [](const PySimulation& s) { return s.sim().size(); })
      .def_property_readonly("params", [](const PySimulation& s) { return s.params(); })
      .def_property_readonly("positions", [](const PySimulation& s) { return s.per_particle([&](std::size_t i) { return s.sim().position(i); }); })
      .def_property_readonly("velocities", [](const PySimulation& s) { return s.per_particle([&](std::size_t i) { return s.sim().velocity(i); }); })
      .def_property_readonly("spins", [](const PySimulation& s) { return s.per_particle([&](std::size_t i) { return s.sim().angular_velocity(i); }); })
      .def_property_readonly("wall", [](const PySimulation& s) {
        const lfo::sim::WallState w = s.sim().wall();
        return py::dict(py::arg("z") = w.z, py::arg("v") = w.v, py::arg("a") = w.a);
      })
      .def_property_readonly("statistics", [](const PySimulation& s) { return statistics_dict(s.sim().statistics()); })
      .def_property_readonly("total_energy", [](const PySimulation& s) { return s.sim().total_energy(); });
}
