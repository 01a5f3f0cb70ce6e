#include "lfo/sim/io/run_folder.hpp"

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include "lfo/base/h5.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/io/blob.hpp"
#include "lfo/sim/io/files.hpp"
#include "lfo/sim/io/summary.hpp"

namespace lfo::sim::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr char kMagic[8] = {'L', 'F', 'O', 'C', 'K', 'P', 'T', '\0'};

// HDF5 (C API) with RAII handles; every call checked (lfo/base/h5.hpp).
using H5 = lfo::base::h5::Handle;
using lfo::base::h5::check;

void attr_string(hid_t obj, const char* name, const std::string& value) {
  // Variable-length UTF-8: h5py reads it as str.
  H5 type(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type");
  check(H5Tset_size(type, H5T_VARIABLE), "size string type");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "set UTF-8");
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "create scalar space");
  H5 a(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "create attribute");
  const char* text = value.c_str();
  check(H5Awrite(a, type, &text), "write attribute");
}

void attr_uint64(hid_t obj, const char* name, std::uint64_t value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "create dataspace");
  H5 a(H5Acreate2(obj, name, H5T_NATIVE_UINT64, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "create attribute");
  check(H5Awrite(a, H5T_NATIVE_UINT64, &value), "write attribute");
}

void attr_double(hid_t obj, const char* name, double value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "create scalar space");
  H5 a(H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "create attribute");
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "write attribute");
}

template <class T>
hid_t native();
template <>
hid_t native<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t native<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
hid_t native<std::int64_t>() { return H5T_NATIVE_INT64; }

template <class T>
void dataset(hid_t group, const char* name, const std::vector<T>& data, std::vector<hsize_t> dims, const char* units,
             const std::string& description) {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total != data.size()) throw std::logic_error(std::string("dataset ") + name + ": size mismatch");
  H5 space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "create dataspace");
  // No modification times in the object headers: the same run gives the same bytes.
  H5 dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "create property list");
  check(H5Pset_obj_track_times(dcpl, 0), "switch off time tracking");
  // Integrity (issue #12.7): each non-empty dataset is one chunk with HDF5's Fletcher-32
  // checksum, which every reader (h5py, lfo-model) verifies on read: a corrupted run.h5 fails
  // to read instead of giving silently wrong numbers.
  if (total > 0) {
    check(H5Pset_chunk(dcpl, static_cast<int>(dims.size()), dims.data()), "set the chunk");
    check(H5Pset_fletcher32(dcpl), "add the Fletcher-32 filter");
  }
  H5 ds(H5Dcreate2(group, name, native<T>(), space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose, "create dataset");
  if (total > 0) check(H5Dwrite(ds, native<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write dataset");
  attr_string(ds, "units", units);
  attr_string(ds, "description", description);
}

/// Normalised columns of a z profile (physics.md §6.5).
struct ProfileColumns {
  std::vector<double> z, z_lower, count, number_density, packing_fraction, vx, vy, vz, temperature, temperature_literal,
      rotational_temperature;
};

ProfileColumns columns(const observe::Profile& prof, double samples, double base_area) {
  ProfileColumns c;
  const double h = prof.bin();
  for (std::size_t k = 0; k < prof.bins().size(); ++k) {
    const observe::ProfileBin& b = prof.bins()[k];
    c.z_lower.push_back(prof.edge(k));
    c.z.push_back(prof.edge(k) + 0.5 * h);
    c.count.push_back(b.count / samples);
    c.number_density.push_back(b.count / (samples * base_area * h));
    c.packing_fraction.push_back(b.volume / (samples * base_area * h));
    const double inv = b.count > 0 ? 1.0 / b.count : kNaN;
    const double Vx = b.vx * inv, Vy = b.vy * inv, Vz = b.vz * inv;
    c.vx.push_back(Vx), c.vy.push_back(Vy), c.vz.push_back(Vz);
    // T_g = (m/3)⟨|v − V|²⟩ with V the window-averaged bin velocity = (⟨|v|²⟩ − |V|²)/3.
    const double T = (b.v2 * inv - (Vx * Vx + Vy * Vy + Vz * Vz)) / 3.0;
    c.temperature.push_back(T);
    c.temperature_literal.push_back(2.0 * T);  // the paper's printed (2/3)⟨|v − V|²⟩ (§6.5)
    c.rotational_temperature.push_back(b.Iw2 * inv / 3.0);
  }
  return c;
}

/// A group without modification times (reproducible files).
hid_t make_group(hid_t parent, const char* name) {
  H5 gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "create property list");
  check(H5Pset_obj_track_times(gcpl, 0), "switch off time tracking");
  return H5Gcreate2(parent, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
}

/// The means of 2-D field bins summed over `samples` samples, appended as columns: number
/// density count/(samples h² l_y), mean velocity V, and T_g = (m/3)(⟨|v|²⟩ − |V|²) (NaN where a
/// bin is empty). One conversion for /fields and /phase.
struct FieldColumns {
  std::vector<double> dens, vx, vy, vz, T;
  void add(const observe::FieldBin& b, double samples, double h, double ly) {
    const double inv = b.count > 0 ? 1.0 / b.count : kNaN;
    const double Vx = b.vx * inv, Vy = b.vy * inv, Vz = b.vz * inv;
    dens.push_back(b.count / (samples * h * h * ly));
    vx.push_back(Vx), vy.push_back(Vy), vz.push_back(Vz);
    T.push_back((b.v2 * inv - (Vx * Vx + Vy * Vy + Vz * Vz)) / 3.0);
  }
};

/// /phase: the phase observer's sums as means (docs/file-formats.md; physics.md §8).
void write_phase_group(hid_t file, const Params& p, const observe::Recorder& rec, const observe::PhaseObserver& ph) {
  H5 g(make_group(file, "phase"), H5Gclose, "create group");
  const auto P = static_cast<hsize_t>(observe::PhaseObserver::kPhaseBins);
  std::vector<double> pc(P), phi(P);
  for (hsize_t k = 0; k < P; ++k) {
    pc[k] = 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(P);
    const auto n = ph.phi_bot_samples()[k];
    phi[k] = n > 0 ? ph.phi_bot_sum()[k] / static_cast<double>(n) : kNaN;
  }
  attr_double(g, "window", ph.window());
  attr_double(g, "bin", ph.bin());
  dataset(g, "phase", pc, {P}, "T", "phase over two drive periods, (t mod 2T)/T, at the centres of the phi_bot bins");
  dataset(g, "phi_bot", phi, {P}, "1", "packing fraction in the floor-frame slab z' in [a, a + 2] per drive-phase bin (physics.md 8)");
  const auto nx = static_cast<hsize_t>(ph.nx());
  const auto W = static_cast<hsize_t>(ph.windows().size());
  hsize_t rows = 0;
  for (const auto& f : ph.windows()) rows = std::max<hsize_t>(rows, f.size() / nx);
  const double h = ph.bin();
  std::vector<double> x(nx), z(rows), start(W);
  FieldColumns c;
  for (hsize_t i = 0; i < nx; ++i) x[i] = (static_cast<double>(i) + 0.5) * h;
  for (hsize_t i = 0; i < rows; ++i) z[i] = (static_cast<double>(i) + 0.5) * h;
  for (hsize_t w = 0; w < W; ++w) {
    start[w] = p.derived.transient + static_cast<double>(w) * ph.window();
    const auto& f = ph.windows()[w];
    const double s = static_cast<double>(std::max<std::int64_t>(1, ph.window_samples()[w]));
    for (hsize_t k = 0; k < rows * nx; ++k) c.add(k < f.size() ? f[k] : observe::FieldBin{}, s, h, p.box.ly);
  }
  dataset(g, "x", x, {nx}, "d", "bin centres in x");
  dataset(g, "z", z, {rows}, "d", "bin centres in z' = z - z_w(t) (floor frame)");
  dataset(g, "window_start", start, {W}, "t_g", "start of each averaging window");
  dataset(g, "window_samples", ph.window_samples(), {W}, "samples", "samples in each window");
  dataset(g, "number_density", c.dens, {W, rows, nx}, "d^-3", "per window, averaged over y; [window][z'][x]");
  dataset(g, "velocity_x", c.vx, {W, rows, nx}, "d/t_g", "mean velocity per window; [window][z'][x]");
  dataset(g, "velocity_y", c.vy, {W, rows, nx}, "d/t_g", "mean velocity per window; [window][z'][x]");
  dataset(g, "velocity_z", c.vz, {W, rows, nx}, "d/t_g", "mean velocity relative to the floor per window; [window][z'][x]");
  dataset(g, "temperature", c.T, {W, rows, nx}, "m d^2/t_g^2", "(m/3)<|v - V|^2> per window, floor frame; [window][z'][x]");
  const hsize_t ns = rec.stroboscopic().size();
  dataset(g, "bed_height", ph.bed_height(), {ns, nx}, "d",
          "stroboscopic local bed height h(x, n): mean z' of the upper half of each x bin at t = (n + 1/4) T");
}

void write_profile_group(hid_t file, const char* name, const ProfileColumns& c, const char* zname, const std::string& frame) {
  H5 g(make_group(file, name), H5Gclose, "create group");
  attr_string(g, "frame", frame);
  const hsize_t n = c.z.size();
  dataset(g, zname, c.z, {n}, "d", "bin centre (" + frame + ")");
  dataset(g, (std::string(zname) + "_lower").c_str(), c.z_lower, {n}, "d", "lower bin edge");
  dataset(g, "count", c.count, {n}, "particles", "mean number of particle centres in the bin per sample");
  dataset(g, "number_density", c.number_density, {n}, "d^-3", "particle centres per volume, time-averaged");
  dataset(g, "packing_fraction", c.packing_fraction, {n}, "1", "exact sphere-slab volume fraction, time-averaged");
  dataset(g, "velocity_x", c.vx, {n}, "d/t_g", "mean velocity, window average per bin");
  dataset(g, "velocity_y", c.vy, {n}, "d/t_g", "mean velocity, window average per bin");
  dataset(g, "velocity_z", c.vz, {n}, "d/t_g", "mean velocity, window average per bin (floor frame: relative to the floor)");
  dataset(g, "temperature", c.temperature, {n}, "m d^2/t_g^2", "translational granular temperature (m/3)<|v - V|^2> (physics.md 6.5)");
  dataset(g, "temperature_literal", c.temperature_literal, {n}, "m d^2/t_g^2", "the paper's printed formula (2/3)<|v - V|^2>");
  dataset(g, "rotational_temperature", c.rotational_temperature, {n}, "m d^2/t_g^2", "I <|w|^2>/3");
}

std::string csv(const ProfileColumns& c, const char* zname, bool full) {
  std::ostringstream os;
  os.precision(10);
  os << zname << ",count,number_density";
  if (full) os << ",packing_fraction,velocity_x,velocity_y,velocity_z,temperature,temperature_literal,rotational_temperature";
  os << '\n';
  for (std::size_t k = 0; k < c.z.size(); ++k) {
    os << c.z[k] << ',' << c.count[k] << ',' << c.number_density[k];
    if (full)
      os << ',' << c.packing_fraction[k] << ',' << c.vx[k] << ',' << c.vy[k] << ',' << c.vz[k] << ',' << c.temperature[k]
         << ',' << c.temperature_literal[k] << ',' << c.rotational_temperature[k];
    os << '\n';
  }
  return os.str();
}

/// The run file, built in memory (HDF5's core driver without a backing store) and returned as its
/// bytes: HDF5 never writes the disk itself, so a full disk or a failed write cannot leave it with
/// an open, half-flushed file (which crashed HDF5 at exit) — write_file_atomic writes the bytes.
std::string write_hdf5(const std::filesystem::path& dest, const Simulation& sim, const observe::Recorder& rec,
                       const std::string& config_toml) {
  // Debian's HDF5 is built without thread safety and an ensemble writes from several threads:
  // one HDF5 user at a time.
  static std::mutex hdf5;
  const std::lock_guard<std::mutex> one(hdf5);
  lfo::base::h5::silence_errors();  // no HDF5-DIAG on stderr: every status is checked here
  const Params& p = sim.params();
  const double samples = static_cast<double>(std::max<std::int64_t>(1, rec.samples()));
  const double area = p.box.lx * p.box.ly;
  H5 fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create a file access list");
  check(H5Pset_fapl_core(fapl, 1 << 20, 0), "select the in-memory driver");
  H5 file(H5Fcreate(dest.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose, "create the in-memory file");
  attr_string(file, "lfo_version", LFO_VERSION);
  attr_string(file, "format", "lfo run 1 (docs/file-formats.md)");
  attr_string(file, "config", config_toml);
  attr_string(file, "ensemble_key", ensemble_key(p));
  attr_uint64(file, "seed", p.init.seed);
  attr_double(file, "n", static_cast<double>(sim.size()));
  attr_double(file, "lx", p.box.lx);
  attr_double(file, "ly", p.box.ly);
  attr_double(file, "g", p.gravity.g);
  attr_double(file, "amplitude", p.drive.shape == DriveShape::none ? 0.0 : p.drive.amplitude);
  attr_double(file, "omega", p.derived.omega);
  attr_double(file, "period", p.derived.period);
  attr_double(file, "strength", std::isfinite(p.derived.strength) ? p.derived.strength : kNaN);
  attr_double(file, "gamma", std::isfinite(p.derived.gamma) ? p.derived.gamma : kNaN);
  attr_double(file, "transient", p.derived.transient);
  attr_double(file, "sample_interval", p.derived.sample_interval);
  attr_string(file, "drive_shape", std::string(to_string(p.drive.shape)));

  {
    H5 g(make_group(file, "series"), H5Gclose, "create group");
    const hsize_t k = rec.time().size();
    dataset(g, "time", rec.time(), {k}, "t_g", "sample times (after the transient)");
    dataset(g, "z_cm", rec.z_cm(), {k}, "d", "centre of mass height, lab frame (mean floor at z = 0)");
    dataset(g, "wall_z", rec.wall_z(), {k}, "d", "floor position z_w(t)");
    // The bottom stress σ_b (physics.md §7.1): the floor's momentum transfer per area and time
    // over each sample interval, (I_k − I_{k−1})/(l_x l_y Δt), at the interval's end t_k, k ≥ 1.
    std::vector<double> sigma, sigma_side;
    for (std::size_t m = 1; m < rec.floor_impulse().size(); ++m) {
      const double dt = rec.time()[m] - rec.time()[m - 1];
      sigma.push_back((rec.floor_impulse()[m] - rec.floor_impulse()[m - 1]) / (area * dt));
      sigma_side.push_back((rec.side_impulse()[m] - rec.side_impulse()[m - 1]) / (area * dt));
    }
    dataset(g, "floor_impulse", rec.floor_impulse(), {k}, "m d/t_g", "vertical momentum given by the floor since t = 0");
    dataset(g, "floor_stress", sigma, {k > 0 ? k - 1 : 0}, "m/(d t_g^2)",
            "sigma_b: floor impulse per base area per time over (t_{k-1}, t_k], k = 1 ... K-1 (physics.md 7.1)");
    dataset(g, "side_wall_stress", sigma_side, {k > 0 ? k - 1 : 0}, "m/(d t_g^2)",
            "vertical impulse of the side walls (friction) per base area per time over (t_{k-1}, t_k]");
    dataset(g, "n_below", rec.n_below(), {k}, "particles", "particles with z < z_cm (for rho_g, physics.md 6.6)");
    const hsize_t G = rec.g_free().size();
    dataset(g, "n_solid", rec.n_solid(), {k, G}, "particles",
            "particles with z_cm < z <= cluster top, one column per g_free (for m_s, physics.md 6.6)");
    dataset(g, "g_free", rec.g_free(), {G}, "d", "free-flight gap criteria of the n_solid columns");
    std::vector<double> st, sz;
    for (std::int64_t i : rec.stroboscopic()) st.push_back(rec.time()[static_cast<std::size_t>(i)]), sz.push_back(rec.z_cm()[static_cast<std::size_t>(i)]);
    dataset(g, "stroboscopic_index", rec.stroboscopic(), {rec.stroboscopic().size()}, "1", "sample indices at t = (n + 1/4) T");
    dataset(g, "stroboscopic_time", st, {st.size()}, "t_g", "times at the wall's maximum");
    dataset(g, "stroboscopic_z_cm", sz, {sz.size()}, "d", "z_cm at the wall's maximum");
    if (const observe::PhaseObserver* ph = rec.phase())
      dataset(g, "kinetic_energy", ph->kinetic_energy(), {k}, "m d^2/t_g^2", "total kinetic energy, translational + rotational (lab frame)");
  }
  {
    H5 g(make_group(file, "profiles"), H5Gclose, "create group");
    attr_double(g, "samples", samples);
    attr_double(g, "bin", p.output.profile_bin);
    write_profile_group(g, "lab", columns(rec.lab(), samples, area), "z", "lab frame");
    write_profile_group(g, "floor", columns(rec.floor_frame(), samples, area), "z", "floor frame, z - z_w(t)");
    write_profile_group(g, "centred", columns(rec.centred(), samples, area), "zeta", "centred, z - z_cm(t)");
  }
  if (p.output.fields) {
    H5 g(make_group(file, "fields"), H5Gclose, "create group");
    const auto nx = static_cast<hsize_t>(rec.field_nx());
    const hsize_t nz = rec.field().size() / nx;
    const double h = rec.field_bin(), fs = static_cast<double>(std::max<std::int64_t>(1, rec.field_samples()));
    std::vector<double> x(nx), z(nz);
    FieldColumns c;
    for (hsize_t i = 0; i < nx; ++i) x[i] = (static_cast<double>(i) + 0.5) * h;
    for (hsize_t i = 0; i < nz; ++i) z[i] = rec.field_z0() + (static_cast<double>(i) + 0.5) * h;
    for (const observe::FieldBin& b : rec.field()) c.add(b, fs, h, p.box.ly);
    attr_double(g, "samples", fs);
    attr_double(g, "bin", h);
    dataset(g, "x", x, {nx}, "d", "bin centres in x");
    dataset(g, "z", z, {nz}, "d", "bin centres in z (lab frame)");
    dataset(g, "number_density", c.dens, {nz, nx}, "d^-3", "averaged over y and the field window; [z][x]");
    dataset(g, "velocity_x", c.vx, {nz, nx}, "d/t_g", "mean velocity; [z][x]");
    dataset(g, "velocity_z", c.vz, {nz, nx}, "d/t_g", "mean velocity; [z][x]");
    dataset(g, "temperature", c.T, {nz, nx}, "m d^2/t_g^2", "(m/3)<|v - V|^2>; [z][x]");
  }
  if (const observe::PhaseObserver* ph = rec.phase()) write_phase_group(file, p, rec, *ph);
  check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush the file image");
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size <= 0) throw std::runtime_error("HDF5: cannot size the file image");
  std::string image(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file, image.data(), image.size()) != size) throw std::runtime_error("HDF5: cannot copy the file image");
  return image;
}

}  // namespace

nlohmann::json write_outputs(const std::filesystem::path& dir, const Simulation& sim, const observe::Recorder& rec,
                             double wall_seconds, const std::string& config_toml, const SummaryAnnotation& annotate) {
  const Params& p = sim.params();
  const double samples = static_cast<double>(std::max<std::int64_t>(1, rec.samples()));
  const double area = p.box.lx * p.box.ly;
  // All or nothing: a failed write (a full disk) removes what this call wrote, so that no run
  // folder holds outputs without their summary, and their space is free for a checkpoint.
  std::vector<std::filesystem::path> written;
  auto put = [&](const char* name, const std::string& content) {
    write_file_atomic(dir / name, content);
    written.push_back(dir / name);
  };
  try {
    put("run.h5", write_hdf5(dir / "run.h5", sim, rec, config_toml));
    put("profile_lab.csv", csv(columns(rec.lab(), samples, area), "z", true));
    put("profile_floor.csv", csv(columns(rec.floor_frame(), samples, area), "z", true));
    put("profile_centred.csv", csv(columns(rec.centred(), samples, area), "zeta", false));
    put("final_state.bin", final_state_bytes(sim));
    nlohmann::json summary = summary_json(sim, wall_seconds);
    if (annotate) summary.update(annotate(dir / "run.h5"));
    put("summary.json", summary.dump(2) + "\n");
    return summary;
  } catch (...) {
    std::error_code ec;
    for (const auto& f : written) std::filesystem::remove(f, ec);
    throw;
  }
}

namespace {

/// A framed file: 8-byte magic, format version (uint32), payload size (uint64), FNV-1a checksum
/// of the payload (uint64), payload. One framing for checkpoint.bin and final_state.bin.
std::string frame(const char (&magic)[8], std::uint32_t version, const BlobWriter& payload) {
  const auto& b = payload.bytes();
  BlobWriter head;
  for (char c : magic) head.put(c);
  head.put(version);
  head.put(static_cast<std::uint64_t>(b.size()));
  head.put(checksum(b.data(), b.size()));
  std::string all(head.bytes().begin(), head.bytes().end());
  all.append(b.begin(), b.end());
  return all;
}

/// The payload of a framed file, checked; `what` names the file's kind in the messages.
std::vector<unsigned char> unframe(const std::filesystem::path& path, const char (&magic)[8], std::uint32_t version, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path.string() + ": no " + what + " to start from");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  constexpr std::size_t head = 8 + 4 + 8 + 8;
  if (bytes.size() < head || std::memcmp(bytes.data(), magic, 8) != 0) throw CheckpointError(path.string() + ": not an lfo " + what);
  BlobReader h(bytes.data() + 8, head - 8);
  std::uint32_t v = 0;
  std::uint64_t size = 0, sum = 0;
  h.get(v), h.get(size), h.get(sum);
  if (v != version)
    throw CheckpointError(path.string() + ": " + what + " format version " + std::to_string(v) + ", this lfo reads " + std::to_string(version));
  if (bytes.size() - head != size) throw CheckpointError(path.string() + ": " + what + " truncated (corrupt)");
  if (checksum(bytes.data() + head, size) != sum) throw CheckpointError(path.string() + ": checksum mismatch (corrupt " + what + ")");
  return {bytes.begin() + head, bytes.end()};
}

constexpr char kStateMagic[8] = {'L', 'F', 'O', 'S', 'T', 'A', 'T', 'E'};
constexpr std::uint32_t kStateVersion = 1;

}  // namespace

std::string final_state_bytes(const Simulation& sim) {
  BlobWriter w;
  const std::size_t n = sim.size();
  w.put(static_cast<std::uint64_t>(n));
  w.put(sim.time());
  std::vector<double> r, v, om;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = sim.position(i), b = sim.velocity(i), c = sim.angular_velocity(i);
    r.insert(r.end(), {a.x, a.y, a.z}), v.insert(v.end(), {b.x, b.y, b.z}), om.insert(om.end(), {c.x, c.y, c.z});
  }
  w.put(r), w.put(v), w.put(om);
  return frame(kStateMagic, kStateVersion, w);
}

ParticleStates read_final_state(const std::filesystem::path& run_dir) {
  const std::filesystem::path path = run_dir / "final_state.bin";
  if (!std::filesystem::exists(path))
    throw CheckpointError(path.string() + ": missing (init.continue_from needs a finished run folder of lfo ≥ 0.2)");
  const std::vector<unsigned char> b = unframe(path, kStateMagic, kStateVersion, "final state");
  try {
    BlobReader rd(b.data(), b.size());
    std::uint64_t n = 0;
    double t = 0;
    std::vector<double> r, v, om;
    rd.get(n), rd.get(t), rd.get(r), rd.get(v), rd.get(om);
    if (!rd.done() || n == 0 || r.size() != 3 * n || v.size() != 3 * n || om.size() != 3 * n)
      throw CheckpointError(path.string() + ": inconsistent sizes (corrupt final state)");
    ParticleStates st;
    for (std::size_t i = 0; i < n; ++i) {
      st.r.push_back({r[3 * i], r[3 * i + 1], r[3 * i + 2]});
      st.v.push_back({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
      st.w.push_back({om[3 * i], om[3 * i + 1], om[3 * i + 2]});
    }
    for (double x : r) if (!std::isfinite(x)) throw CheckpointError(path.string() + ": a position is not finite (corrupt final state)");
    for (double x : v) if (!std::isfinite(x)) throw CheckpointError(path.string() + ": a velocity is not finite (corrupt final state)");
    for (double x : om) if (!std::isfinite(x)) throw CheckpointError(path.string() + ": a spin is not finite (corrupt final state)");
    return st;
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(path.string() + ": " + e.what());
  }
}

ParticleStates starting_state(const Params& p) {
  if (p.init.kind != InitKind::continue_run) return initial_state(p);
  const std::string key = "init.continue_from = '" + p.init.continue_from.substr(0, 200) + "'";
  ParticleStates st;
  try {
    st = read_final_state(p.init.continue_from);
  } catch (const CheckpointError& e) {
    throw CheckpointError(key + ": " + e.what());
  }
  // The state must fit this run's box: the same N, inside the side walls, above the floor at
  // t = 0 (every drive starts with z_w(0) = 0; a run that ended with its floor raised left its
  // particles higher still).
  if (static_cast<std::int64_t>(st.r.size()) != p.derived.n)
    throw CheckpointError(key + ": its final state has " + std::to_string(st.r.size()) + " particles, this config " +
                          std::to_string(p.derived.n) + ": allowed the same N (particles.n or particles.filling × l_x l_y)");
  const double z_floor = Drive(p.drive.shape, p.drive.amplitude, p.derived.omega).at(0.0).z;
  for (std::size_t i = 0; i < st.r.size(); ++i) {
    const Vec3& r = st.r[i];
    const bool out_x = p.box.x == SideBoundary::wall && (r.x < kRadius - 1e-9 || r.x > p.box.lx - kRadius + 1e-9);
    const bool out_y = p.box.y == SideBoundary::wall && (r.y < kRadius - 1e-9 || r.y > p.box.ly - kRadius + 1e-9);
    const bool below = p.box.z == ZBoundary::open && r.z < z_floor + kRadius - 1e-9;
    if (out_x || out_y || below)
      throw CheckpointError(key + ": particle " + std::to_string(i) + " at (" + std::to_string(r.x) + ", " + std::to_string(r.y) + ", " +
                            std::to_string(r.z) + ") lies outside this config's box (" + (below ? "below the floor" : "beyond a side wall") +
                            "): allowed a run of the same box");
  }
  return st;
}

void write_checkpoint(const std::filesystem::path& dir, const Simulation& sim, const observe::Recorder& rec,
                      double wall_seconds, const std::string& config_toml) {
  BlobWriter payload;
  payload.put(config_toml);
  payload.put(wall_seconds);
  sim.save_state(payload);
  rec.save(payload);
  write_file_atomic(dir / "checkpoint.bin", frame(kMagic, kCheckpointVersion, payload));
}

double read_checkpoint(const std::filesystem::path& dir, Simulation& sim, observe::Recorder& rec,
                       const std::string& config_toml) {
  const std::filesystem::path path = dir / "checkpoint.bin";
  if (!std::filesystem::exists(path)) throw CheckpointError(path.string() + ": no checkpoint to resume from");
  const std::vector<unsigned char> bytes = unframe(path, kMagic, kCheckpointVersion, "checkpoint");
  try {
    BlobReader r(bytes.data(), bytes.size());
    std::string stored;
    double wall = 0;
    r.get(stored);
    if (stored != config_toml)
      throw CheckpointError(path.string() + ": the checkpoint belongs to another configuration than " +
                            (dir / "config.toml").string());
    r.get(wall);
    sim.restore_state(r);
    rec.restore(r);
    if (!r.done()) throw CheckpointError(path.string() + ": trailing bytes (corrupt checkpoint)");
    return wall;
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(path.string() + ": " + e.what());
  }
}

}  // namespace lfo::sim::io
