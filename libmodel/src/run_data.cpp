#include "lfo/model/run_data.hpp"

#include <hdf5.h>

#include <cmath>
#include <limits>
#include <string>
#include <sstream>

#include "lfo/base/h5.hpp"
#include "lfo/model/models.hpp"

namespace lfo::model {
namespace {

using lfo::base::h5::Handle;

/// An HDF5 open that may fail (the caller turns a failure into its own message).
Handle probe(hid_t id, herr_t (*close)(hid_t)) { return Handle::probe(id, close); }

std::vector<double> read_doubles(hid_t file, const std::string& name, const std::string& where, std::vector<hsize_t>* dims = nullptr) {
  const Handle ds = probe(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) throw InputError(where + ": malformed run file: no dataset " + name);
  const Handle sp = probe(H5Dget_space(ds), H5Sclose);
  if (!sp.valid()) throw InputError(where + ": malformed run file: dataset " + name + " has no dataspace");
  const int rank = H5Sget_simple_extent_ndims(sp);
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(rank, 1)), 1);
  if (rank > 0) H5Sget_simple_extent_dims(sp, d.data(), nullptr);
  // A damaged dataspace may claim any size: no dataset holds more values than the file has bytes
  // (the datasets are stored unfiltered but for a checksum).
  hsize_t file_bytes = 0;
  H5Fget_filesize(file, &file_bytes);
  long double total_ld = 1;
  for (hsize_t x : d) total_ld *= static_cast<long double>(x);
  if (total_ld * 8 > static_cast<long double>(file_bytes) + 4096) {
    throw InputError(where + ": malformed run file: dataset " + name + " claims more values than the file holds (corrupt)");
  }
  hsize_t total = 1;
  for (hsize_t x : d) total *= x;
  std::vector<double> out(total);
  herr_t st = 0;
  if (total > 0) st = H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  if (st < 0) throw InputError(where + ": cannot read " + name + " (corrupt: its Fletcher-32 checksum or the file's structure fails)");
  if (dims) *dims = d;
  return out;
}

double read_attr(hid_t file, const char* name, const std::string& where) {
  if (H5Aexists(file, name) <= 0) throw InputError(where + ": malformed run file: no attribute " + name);
  const Handle a = probe(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  double v = 0;
  const herr_t st = a.valid() ? H5Aread(a, H5T_NATIVE_DOUBLE, &v) : -1;
  if (st < 0) throw InputError(where + ": cannot read attribute " + name);
  return v;
}

std::string read_string_attr(hid_t file, const char* name) {
  if (H5Aexists(file, name) <= 0) return {};
  const Handle a = probe(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) return {};
  const Handle t = probe(H5Aget_type(a), H5Tclose);
  std::string out;
  if (t.valid() && H5Tis_variable_str(t) > 0) {
    char* s = nullptr;
    if (H5Aread(a, t, &s) >= 0 && s) {
      out = s;
      H5free_memory(s);
    }
  }
  return out;
}

/// /phase, the floor-frame φ profile and the stroboscopic kinetic energy (docs/file-formats.md).
void read_phase(hid_t file, const std::string& where, RunData& r) {
  PhaseData& d = r.phase;
  d.lx = r.lx, d.ly = r.ly;
  // Periodic in x: the [box] section of the config says x = "periodic".
  const auto box = r.config.find("[box]");
  const auto next = box == std::string::npos ? box : r.config.find("\n[", box + 1);
  d.x_walls = box == std::string::npos || r.config.substr(box, next - box).find("x = \"periodic\"") == std::string::npos;
  d.phi_floor.centre = read_doubles(file, "/profiles/floor/z", where);
  d.phi_floor.value = read_doubles(file, "/profiles/floor/packing_fraction", where);
  d.phi_floor.bin = d.phi_floor.centre.size() > 1 ? d.phi_floor.centre[1] - d.phi_floor.centre[0] : 0.0;
  d.phi_bot = read_doubles(file, "/phase/phi_bot", where);
  const std::vector<double> x = read_doubles(file, "/phase/x", where), z = read_doubles(file, "/phase/z", where);
  d.nx = x.size(), d.rows = z.size();
  d.bin = x.size() > 1 ? x[1] - x[0] : (x.empty() ? 1.0 : 2.0 * x[0]);
  d.window_samples = read_doubles(file, "/phase/window_samples", where);
  d.density = read_doubles(file, "/phase/number_density", where);
  d.vx = read_doubles(file, "/phase/velocity_x", where);
  d.vy = read_doubles(file, "/phase/velocity_y", where);
  d.vz = read_doubles(file, "/phase/velocity_z", where);
  d.temperature = read_doubles(file, "/phase/temperature", where);
  d.bed_height = read_doubles(file, "/phase/bed_height", where);
  const std::vector<double> ke = read_doubles(file, "/series/kinetic_energy", where);
  const std::vector<double> strobe = read_doubles(file, "/series/stroboscopic_index", where);
  const std::size_t plane = d.rows * d.nx, W = d.window_samples.size();
  if (d.density.size() != W * plane || d.vx.size() != W * plane || d.vy.size() != W * plane || d.vz.size() != W * plane ||
      d.temperature.size() != W * plane || d.phi_floor.centre.size() != d.phi_floor.value.size() ||
      (d.nx > 0 && d.bed_height.size() != strobe.size() * d.nx))
    throw InputError(where + ": malformed run file: the /phase arrays do not fit together");
  for (double s : strobe) {
    if (!(s >= 0) || s >= static_cast<double>(ke.size())) throw InputError(where + ": malformed run file: a stroboscopic index is out of range");
    d.strobe_kinetic.push_back(ke[static_cast<std::size_t>(s)]);
  }
  d.present = true;
}

}  // namespace

TwoPhaseInput RunData::two_phase_input() const {
  TwoPhaseInput in;
  in.z_cm = z_cm.values;
  in.wall_z = wall_z;
  in.n_below = n_below;
  in.n_solid = n_solid;
  in.g_free = g_free;
  in.base_area = lx * ly;
  in.particles = n;
  in.centred = centred;
  return in;
}

RunData read_run(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "run.h5";
  const std::string where = path.string();
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": no such run folder");
  if (!std::filesystem::exists(path)) throw InputError(where + ": missing (is the run finished? lfo-sim resume continues it)");
  lfo::base::h5::silence_errors();  // no HDF5-DIAG on stderr: every status becomes one message
  const Handle file = probe(H5Fopen(where.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) throw InputError(where + ": not an HDF5 file");
  const hid_t fid = file;
  RunData r;
  r.dir = dir;
  r.config = read_string_attr(fid, "config");
  // The ensemble key and seed as libsim records them; folders written before lfo 0.2 lack them:
  // then the config text without its seed line is the key, and the seed is read from it.
  r.ensemble_key = read_string_attr(fid, "ensemble_key");
  const bool keyed = !r.ensemble_key.empty();
  std::istringstream cfg(r.config);
  for (std::string line; std::getline(cfg, line);) {
    if (line.rfind("seed =", 0) == 0) {
      try {
        r.seed = std::stoll(line.substr(6));
      } catch (const std::exception&) {
        throw InputError(where + ": malformed config attribute: the seed line '" + line.substr(0, 40) + "' is not an integer");
      }
    } else if (!keyed) {
      r.ensemble_key += line + "\n";
    }
  }
  if (H5Aexists(fid, "seed") > 0) {
    const Handle a = probe(H5Aopen(fid, "seed", H5P_DEFAULT), H5Aclose);
    std::uint64_t seed = 0;
    if (a.valid() && H5Aread(a, H5T_NATIVE_UINT64, &seed) >= 0) r.seed = static_cast<std::int64_t>(seed);
  }
  r.n = read_attr(fid, "n", where);
  r.lx = read_attr(fid, "lx", where);
  r.ly = read_attr(fid, "ly", where);
  r.g = read_attr(fid, "g", where);
  r.amplitude = read_attr(fid, "amplitude", where);
  r.omega = read_attr(fid, "omega", where);
  r.period = read_attr(fid, "period", where);
  r.strength = read_attr(fid, "strength", where);
  r.gamma = read_attr(fid, "gamma", where);
  r.sample_interval = read_attr(fid, "sample_interval", where);
  const std::vector<double> t = read_doubles(fid, "/series/time", where);
  r.z_cm.values = read_doubles(fid, "/series/z_cm", where);
  r.z_cm.dt = r.sample_interval;
  r.z_cm.t0 = t.empty() ? 0.0 : t.front();
  r.wall_z = read_doubles(fid, "/series/wall_z", where);
  r.n_below = read_doubles(fid, "/series/n_below", where);
  std::vector<hsize_t> dims;
  const std::vector<double> solid = read_doubles(fid, "/series/n_solid", where, &dims);
  r.g_free = read_doubles(fid, "/series/g_free", where);
  const std::size_t K = r.z_cm.values.size(), G = r.g_free.size();
  if (r.wall_z.size() != K || r.n_below.size() != K || solid.size() != K * G)
    throw InputError(where + ": malformed run file: series of different lengths");
  r.n_solid.assign(G, std::vector<double>(K));
  for (std::size_t k = 0; k < K; ++k)
    for (std::size_t g = 0; g < G; ++g) r.n_solid[g][k] = solid[k * G + g];
  r.centred.centre = read_doubles(fid, "/profiles/centred/zeta", where);
  r.centred.value = read_doubles(fid, "/profiles/centred/number_density", where);
  r.centred.bin = r.centred.centre.size() > 1 ? r.centred.centre[1] - r.centred.centre[0] : 0.0;
  if (H5Lexists(fid, "phase", H5P_DEFAULT) > 0) read_phase(fid, where, r);
  r.lab.z = read_doubles(fid, "/profiles/lab/z", where);
  r.lab.n = read_doubles(fid, "/profiles/lab/number_density", where);
  r.lab.phi = read_doubles(fid, "/profiles/lab/packing_fraction", where);
  r.lab.T = read_doubles(fid, "/profiles/lab/temperature", where);
  if (r.lab.n.size() != r.lab.z.size() || r.lab.phi.size() != r.lab.z.size() || r.lab.T.size() != r.lab.z.size())
    throw InputError(where + ": malformed run file: the /profiles/lab columns have different lengths");
  if (H5Lexists(fid, "/profiles/heat_flux", H5P_DEFAULT) > 0) {
    RunData::HeatFlux& h = r.heat_flux;
    h.z = read_doubles(fid, "/profiles/heat_flux/z", where);
    h.kinetic = read_doubles(fid, "/profiles/heat_flux/kinetic_flux", where);
    h.collisional = read_doubles(fid, "/profiles/heat_flux/collisional_flux", where);
    h.sink = read_doubles(fid, "/profiles/heat_flux/sink", where);
    if (h.kinetic.size() != h.z.size() || h.collisional.size() != h.z.size() || h.sink.size() != h.z.size())
      throw InputError(where + ": malformed run file: the /profiles/heat_flux columns have different lengths");
    h.present = true;
  }
  // The stresses and the kinetic energy (since 0.2.0; optional before).
  for (auto [name, ts] : {std::pair<const char*, TimeSeries*>{"floor_stress", &r.floor_stress}, {"side_wall_stress", &r.side_wall_stress}}) {
    if (H5Lexists(fid, (std::string("/series/") + name).c_str(), H5P_DEFAULT) <= 0) continue;
    ts->values = read_doubles(fid, std::string("/series/") + name, where);
    ts->dt = r.sample_interval;
    ts->t0 = r.z_cm.t0 + r.sample_interval;
    if (ts->values.size() + 1 != K) throw InputError(where + ": malformed run file: /series/" + name + " is not one shorter than z_cm");
    for (double v : ts->values)
      if (!std::isfinite(v)) throw InputError(where + ": /series/" + name + " holds a NaN or infinite value");
  }
  if (H5Lexists(fid, "/series/kinetic_energy", H5P_DEFAULT) > 0) {
    const std::vector<double> ke = read_doubles(fid, "/series/kinetic_energy", where);
    if (ke.size() == K && K > 0) r.kinetic_energy_mean = mean(ke);
  }
  if (!(r.n > 0) || !(r.lx > 0) || !(r.ly > 0)) throw InputError(where + ": n, lx, ly must be > 0");
  if (!(r.sample_interval > 0)) throw InputError(where + ": sample_interval must be > 0");
  // Series that no run can have recorded are refused, not fitted (issue #25 item 3: n_below = −1
  // gave ρ_g = 0.051 for 0.146 without a word): every value finite, the samples Δt apart (to
  // round-off), the floor within its stroke, the counts whole numbers within 0 … N.
  const double reach = std::isfinite(r.amplitude) && r.amplitude >= 0 ? r.amplitude * (1.0 + 1e-12) : std::numeric_limits<double>::infinity();
  auto count_ok = [&](double c) { return c >= 0 && c <= r.n && c == std::floor(c); };
  if (t.size() != K) throw InputError(where + ": malformed run file: /series/time is not as long as z_cm");
  for (std::size_t k = 0; k < K; ++k) {
    std::string at = std::to_string(k);  // "[k]" (built so: GCC 12's -Wrestrict misfires on "[" + …)
    at.insert(at.begin(), '['), at.push_back(']');
    if (!std::isfinite(r.z_cm.values[k])) throw InputError(where + ": z_cm" + at + " is NaN or infinite");
    const double tk = t.front() + static_cast<double>(k) * r.sample_interval;
    if (!(std::fabs(t[k] - tk) <= 1e-9 * (1.0 + std::fabs(tk))))
      throw InputError(where + ": /series/time" + at + " = " + std::to_string(t[k]) + " is not sample_interval after the one before (corrupt or edited)");
    if (!(std::fabs(r.wall_z[k]) <= reach)) throw InputError(where + ": /series/wall_z" + at + " lies outside the floor's stroke ±amplitude");
    if (!count_ok(r.n_below[k])) throw InputError(where + ": /series/n_below" + at + " is not a count within 0 … n");
    for (std::size_t g = 0; g < G; ++g)
      if (!count_ok(r.n_solid[g][k])) throw InputError(where + ": /series/n_solid" + at + " is not a count within 0 … n");
  }
  for (const std::vector<double>* v : {&r.centred.value, &r.lab.n, &r.lab.phi})
    for (double x : *v)
      if (!(x >= 0) || !std::isfinite(x)) throw InputError(where + ": a density profile holds a negative, NaN or infinite value");
  return r;
}

}  // namespace lfo::model
