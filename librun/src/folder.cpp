#include "lfo/run/folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>

namespace lfo::run {

namespace fs = std::filesystem;

FolderStatus folder_status(const fs::path& d) {
  if (!fs::exists(d / "config.toml")) return FolderStatus::empty;
  if (fs::exists(d / "checkpoint.bin")) return FolderStatus::interrupted;
  if (fs::exists(d / "summary.json") && fs::exists(d / "run.h5")) return FolderStatus::finished;
  return FolderStatus::configured;
}

std::string_view to_string(FolderStatus s) {
  switch (s) {
    case FolderStatus::empty: return "empty";
    case FolderStatus::configured: return "configured";
    case FolderStatus::interrupted: return "interrupted";
    case FolderStatus::finished: return "finished";
  }
  return "empty";
}

// A run has finished when its outputs are written and no checkpoint is left to resume (config.toml
// is not asked for: a run folder always holds it, and the definition predates folder_status).
bool finished_run(const fs::path& d) {
  return fs::exists(d / "summary.json") && fs::exists(d / "run.h5") && !fs::exists(d / "checkpoint.bin");
}

std::vector<fs::path> ensemble_members(const fs::path& d) {
  std::vector<fs::path> members;
  if (!fs::is_directory(d) || fs::exists(d / "config.toml")) return members;
  for (const auto& e : fs::directory_iterator(d))
    if (e.is_directory() && e.path().filename().string().rfind("seed-", 0) == 0 && fs::exists(e.path() / "config.toml"))
      members.push_back(e.path());
  std::sort(members.begin(), members.end());
  return members;
}

std::string seed_folder(std::int64_t s) {
  char name[32];
  std::snprintf(name, sizeof name, "seed-%04lld", static_cast<long long>(s));
  return name;
}

std::vector<std::int64_t> parse_seeds(const std::string& spec, std::string_view flag) {
  const std::string f(flag);
  std::vector<std::int64_t> out;
  std::stringstream ss(spec);
  std::string part;
  auto num = [&](const std::string& s) {
    std::size_t pos = 0;
    long long v = -1;
    try {
      v = std::stoll(s, &pos);
    } catch (...) {
    }
    if (pos != s.size() || v < 0) throw BadInput(f + " '" + spec + "': expected seeds ≥ 0 as A-B or A,B,C");
    return static_cast<std::int64_t>(v);
  };
  while (std::getline(ss, part, ',')) {
    const auto dash = part.find('-');
    if (dash == std::string::npos) {
      out.push_back(num(part));
    } else {
      const std::int64_t a = num(part.substr(0, dash)), b = num(part.substr(dash + 1));
      if (b < a || b - a > 100000) throw BadInput(f + " '" + spec + "': a range A-B needs A ≤ B (at most 100000 seeds)");
      for (std::int64_t s = a; s <= b; ++s) out.push_back(s);
    }
  }
  if (out.empty()) throw BadInput(f + " '" + spec + "': no seed given");
  std::vector<std::int64_t> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  if (const auto d = std::adjacent_find(sorted.begin(), sorted.end()); d != sorted.end())
    throw BadInput(f + " '" + spec + "': seed " + std::to_string(*d) + " is given twice (one realisation, one folder)");
  return out;
}

LockHolder parse_holder(const std::string& text) {
  LockHolder h;
  std::istringstream in(text);
  in >> h.pid >> h.host;
  return h;
}

std::optional<LockHolder> lock_holder(const fs::path& dir) {
  const fs::path path = dir / ".lfo-lock";
  if (!fs::exists(path)) return std::nullopt;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  // A shared lock is refused while a writer holds its exclusive one (and taken for an instant otherwise).
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  std::optional<LockHolder> out;
  if (held) {
    char buf[320] = {0};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    out = parse_holder(n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string());
  }
  ::close(fd);
  return out;
}

FolderLock::FolderLock(const fs::path& dir) {
  const fs::path path = dir / ".lfo-lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot open the folder's lock file");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[320] = {0};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    const LockHolder h = parse_holder(n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string());
    throw BadInput("'" + dir.string() + "' is being written by a live lfo-sim (PID " + (h.pid.empty() ? "unknown" : h.pid) +
                   (h.host.empty() ? "" : " on " + h.host) + "): wait for it to finish or stop it (SIGTERM checkpoints it)");
  }
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  const std::string me = std::to_string(::getpid()) + " " + host;
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    // The lock holds without the PID; only the refusal's message loses it.
  }
}

FolderLock::~FolderLock() { ::close(fd_); }

void remove_temporary_files(const fs::path& dir) {
  // ".NAME.PID.tmp" (lfo/base/files.hpp) of a writer that died mid-write: the caller holds the
  // folder's lock, so no live writer owns them.
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.size() > 5 && n.front() == '.' && n.ends_with(".tmp")) fs::remove(e.path());
  }
}

void clear_run_folder(const fs::path& dir) {
  for (const char* f : {"config.toml", "run.h5", "summary.json", "profile_lab.csv", "profile_floor.csv", "profile_centred.csv",
                        "checkpoint.bin", "final_state.bin", "spectrum.csv", "spectrum_welch.csv", ".lfo-failed"})
    fs::remove(dir / f);
  remove_temporary_files(dir);
  if (fs::is_directory(dir / "snapshots"))
    for (const auto& e : fs::directory_iterator(dir / "snapshots"))
      if (e.path().extension() == ".vtk") fs::remove(e.path());
}

}  // namespace lfo::run
