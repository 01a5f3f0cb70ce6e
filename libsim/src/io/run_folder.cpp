#include "lfo/sim/io/run_folder.hpp"

#include <hdf5.h>

#include <algorithm>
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
#include "lfo/sim/io/sections.hpp"
#include "lfo/sim/io/summary.hpp"
#include "lfo/sim/io/h5_write.hpp"
#include "lfo/sim/lattice.hpp"

namespace lfo::sim::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr char kMagic[8] = {'L', 'F', 'O', 'C', 'K', 'P', 'T', '\0'};

// HDF5 (C API) with RAII handles; every call checked (lfo/base/h5.hpp).
using H5 = lfo::base::h5::Handle;
using lfo::base::h5::check;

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
  H5 fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create a file access list");
  check(H5Pset_fapl_core(fapl, 1 << 20, 0), "select the in-memory driver");
  const H5Group file(H5Fcreate(dest.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose, "create the in-memory file");
  file.attr("lfo_version", LFO_VERSION);
  file.attr("format", "lfo run 1 (docs/file-formats.md)");
  file.attr("config", config_toml);
  file.attr("ensemble_key", ensemble_key(p));
  file.attr("seed", static_cast<std::uint64_t>(p.init.seed));
  file.attr("n", static_cast<double>(sim.size()));
  file.attr("lx", p.box.lx);
  file.attr("ly", p.box.ly);
  file.attr("g", p.gravity.g);
  file.attr("amplitude", p.drive.shape == DriveShape::none ? 0.0 : p.drive.amplitude);
  file.attr("omega", p.derived.omega);
  file.attr("period", p.derived.period);
  file.attr("strength", std::isfinite(p.derived.strength) ? p.derived.strength : kNaN);
  file.attr("gamma", std::isfinite(p.derived.gamma) ? p.derived.gamma : kNaN);
  file.attr("transient", p.derived.transient);
  file.attr("sample_interval", p.derived.sample_interval);
  file.attr("drive_shape", std::string(to_string(p.drive.shape)));

  rec.write(file);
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
  // All or nothing: a failed write (a full disk) removes what this call wrote, so that no run
  // folder holds outputs without their summary, and their space is free for a checkpoint.
  std::vector<std::filesystem::path> written;
  auto put = [&](const char* name, const std::string& content) {
    write_file_atomic(dir / name, content);
    written.push_back(dir / name);
  };
  try {
    put("run.h5", write_hdf5(dir / "run.h5", sim, rec, config_toml));
    put("profile_lab.csv", rec.profiles().csv_lab());
    put("profile_floor.csv", rec.profiles().csv_floor());
    put("profile_centred.csv", rec.profiles().csv_centred());
    put("final_state.bin", final_state_bytes(sim));
    nlohmann::json summary = summary_json(sim, rec, wall_seconds);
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

constexpr char kStateMagic[8] = {'L', 'F', 'O', 'S', 'T', 'A', 'T', 'E'};
constexpr std::uint32_t kStateVersion = 1;

/// The checksum's offset basis by file kind: the standard FNV-1a basis for checkpoints (format
/// 9 on); final_state.bin format 1 keeps the variant it was written with (docs/file-formats.md).
std::uint64_t basis_of(const char (&magic)[8]) {
  return std::memcmp(magic, kStateMagic, 8) == 0 ? lfo::base::kFnv1aBasisLfo1 : lfo::base::kFnv1aBasis;
}

/// A framed file: 8-byte magic, format version (uint32), payload size (uint64), FNV-1a checksum
/// of the payload (uint64), payload. One framing for checkpoint.bin and final_state.bin.
std::string frame(const char (&magic)[8], std::uint32_t version, const std::vector<unsigned char>& b) {
  const std::uint64_t basis = basis_of(magic);
  BlobWriter head;
  for (char c : magic) head.put(c);
  head.put(version);
  head.put(static_cast<std::uint64_t>(b.size()));
  head.put(checksum(b.data(), b.size(), basis));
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
    throw CheckpointError(path.string() + ": " + what + " format version " + std::to_string(v) + ", this lfo reads " + std::to_string(version) +
                          ": finish it with the lfo that wrote it, or run it again");
  if (bytes.size() - head < size) throw CheckpointError(path.string() + ": " + what + " truncated (corrupt)");
  if (bytes.size() - head > size)  // issue #25 item 8: this used to be called "truncated"
    throw CheckpointError(path.string() + ": " + std::to_string(bytes.size() - head - size) + " bytes after the " + what +
                          "'s payload (appended to, or two files in one: corrupt)");
  if (checksum(bytes.data() + head, size, basis_of(magic)) != sum) throw CheckpointError(path.string() + ": checksum mismatch (corrupt " + what + ")");
  return {bytes.begin() + head, bytes.end()};
}

}  // namespace

std::string final_state_bytes(const Simulation& sim) {
  ParticleStates st;
  for (std::size_t i = 0; i < sim.size(); ++i)
    st.r.push_back(sim.position(i)), st.v.push_back(sim.velocity(i)), st.w.push_back(sim.angular_velocity(i));
  return final_state_bytes(st, sim.time());
}

std::string final_state_bytes(const ParticleStates& st, double t) {
  BlobWriter w;
  const std::size_t n = st.r.size();
  w.put(static_cast<std::uint64_t>(n));
  w.put(t);
  std::vector<double> r, v, om;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &a = st.r[i], &b = st.v[i], &c = st.w[i];
    r.insert(r.end(), {a.x, a.y, a.z}), v.insert(v.end(), {b.x, b.y, b.z}), om.insert(om.end(), {c.x, c.y, c.z});
  }
  w.put(r), w.put(v), w.put(om);
  return frame(kStateMagic, kStateVersion, w.bytes());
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
  // What the engine cannot run from (issue #25 item 4), refused as a checkpoint's state is:
  // a height beyond the cell grid's cap, a speed beyond the restore's bound, two spheres
  // overlapping beyond round-off (a finished run's final state overlaps by < 1e-12 d).
  const double cap = grid_height_cap(p);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < st.r.size(); ++i) {
    if (p.box.z == ZBoundary::open && !(st.r[i].z < cap))
      throw CheckpointError(key + ": particle " + std::to_string(i) + " at z = " + std::to_string(st.r[i].z) +
                            " d lies above the cell grid's cap z = " + std::to_string(cap) + " d of this box: allowed below it");
    top = std::max(top, st.r[i].z);
  }
  const double v_max = speed_bound(p, top);
  for (std::size_t i = 0; i < st.r.size(); ++i)
    if (!(norm(st.v[i]) <= v_max) || !(norm(st.w[i]) <= 1e3 * v_max))
      throw CheckpointError(key + ": particle " + std::to_string(i) + " moves at |v| = " + std::to_string(norm(st.v[i])) +
                            " d/t_g, |ω| = " + std::to_string(norm(st.w[i])) + " /t_g: allowed |v| ≤ " + std::to_string(v_max) +
                            " and |ω| ≤ 1000 × that (far above what the drive and a fall give)");
  constexpr double kOverlapTolerance = 1e-6;
  if (const PairOverlap o = deepest_overlap(st.r, p, kOverlapTolerance); o.depth > kOverlapTolerance)
    throw CheckpointError(key + ": particles " + std::to_string(o.i) + " and " + std::to_string(o.j) + " overlap by " +
                          std::to_string(o.depth) + " d: allowed at most 1e-6 d (hard spheres)");
  return st;
}

void write_checkpoint(const std::filesystem::path& dir, const Simulation& sim, const observe::Recorder& rec,
                      double wall_seconds, const std::string& config_toml) {
  SectionWriter payload;
  payload.put("config", config_toml);
  payload.put("wall_seconds", wall_seconds);
  sim.save_state(payload);
  rec.save(payload);
  write_file_atomic(dir / "checkpoint.bin", frame(kMagic, kCheckpointVersion, payload.bytes()));
}

double read_checkpoint(const std::filesystem::path& dir, Simulation& sim, observe::Recorder& rec,
                       const std::string& config_toml) {
  const std::filesystem::path path = dir / "checkpoint.bin";
  if (!std::filesystem::exists(path)) throw CheckpointError(path.string() + ": no checkpoint to resume from");
  const std::vector<unsigned char> bytes = unframe(path, kMagic, kCheckpointVersion, "checkpoint");
  try {
    const SectionReader r(bytes.data(), bytes.size());
    std::string stored;
    double wall = 0;
    r.get("config", stored);
    // The same text, or the same parameters: a checkpoint of an earlier lfo lacks the keys added
    // since, which its config then takes at their defaults (engine.riding = false).
    auto same_params = [&] {
      try {
        return parse_config(stored, {}, "checkpoint") == parse_config(config_toml, {}, "config");
      } catch (const std::exception&) {
        return false;
      }
    };
    if (stored != config_toml && !same_params())
      throw CheckpointError(path.string() + ": the checkpoint belongs to another configuration than " +
                            (dir / "config.toml").string());
    r.get("wall_seconds", wall);
    sim.restore_state(r);
    rec.restore(r, sim);
    return wall;
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(path.string() + ": " + e.what());
  }
}

}  // namespace lfo::sim::io
