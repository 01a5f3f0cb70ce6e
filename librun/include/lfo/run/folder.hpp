// What a run folder and an ensemble folder are, for every tool and for Python
// (docs/file-formats.md): one definition of a folder's status, its writer's lock, the files a
// run owns, an ensemble's members and their folder names.
#pragma once

#include <cstdint>
#include <optional>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "lfo/base/error.hpp"

namespace lfo::run {

/// Bad input found by lfo::run itself (flags, folders, seed lists): the message names it and what
/// is allowed; the tools exit with status 2.
struct BadInput : lfo::Error {
  explicit BadInput(const std::string& what) : lfo::Error(lfo::ErrorKind::input, what) {}
};

/// A run folder's state, from its files alone (no lock taken, nothing read):
///   empty       no config.toml (not a run, or not yet one);
///   configured  config.toml, no checkpoint and no outputs: written and not started, or stopped
///               before its first checkpoint (resume runs it from the start, bit for bit);
///   interrupted checkpoint.bin: resume continues from it (also a finished run whose outputs
///               could not be written, e.g. on a full disk);
///   finished    summary.json and run.h5, and no checkpoint left.
enum class FolderStatus { empty, configured, interrupted, finished };
// (A run that failed at run time also leaves DIR/.lfo-failed with its error line: sweep status
// reports it as failed; the folder's status stays what its files say.)

FolderStatus folder_status(const std::filesystem::path& dir);
std::string_view to_string(FolderStatus s);

/// folder_status(dir) == finished.
bool finished_run(const std::filesystem::path& dir);

/// An ensemble folder (lfo-sim run --seeds … --out DIR): no config.toml of its own, members
/// DIR/seed-NNNN/ with one each. Returns the members in name order (empty: not an ensemble).
std::vector<std::filesystem::path> ensemble_members(const std::filesystem::path& dir);

/// An ensemble member's folder name: "seed-0007" (at least four digits).
std::string seed_folder(std::int64_t seed);

/// "1-10", "1,3,5", "7" or a mix ("1-3,9"): seeds ≥ 0, each once. BadInput naming `flag`.
std::vector<std::int64_t> parse_seeds(const std::string& text, std::string_view flag = "--seeds");

/// The process that writes a run folder: its PID and host (DIR/.lfo-lock's "PID HOST").
struct LockHolder {
  std::string pid, host;
};
LockHolder parse_holder(const std::string& text);
/// The live writer of `dir`, if one holds its lock (nullopt: none). Takes a shared lock for an
/// instant where none is held.
std::optional<LockHolder> lock_holder(const std::filesystem::path& dir);

/// One writer per run folder: an exclusive flock on DIR/.lfo-lock, held while this object lives
/// (released by the kernel when the process exits, however it exits). The file holds the
/// writer's PID and host, named when a second writer is refused (BadInput).
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Removes the temporary files (".NAME.PID.tmp") a writer that died mid-write left in `dir`; the
/// caller holds the folder's lock (issue #25 item 6: they survived a resume, taking the space
/// a nearly full disk needed).
void remove_temporary_files(const std::filesystem::path& dir);

/// Removes the files a run owns (and the temporary files of a writer that died mid-write, and
/// snapshots/*.vtk): --force clears exactly these before a new run; nothing else in DIR is touched.
void clear_run_folder(const std::filesystem::path& dir);

}  // namespace lfo::run
