// What a run folder and an ensemble folder are, for every tool (docs/file-formats.md).
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace lfo::tools {

/// A run has finished when its outputs are written and no checkpoint is left to resume.
inline bool finished_run(const std::filesystem::path& d) {
  return std::filesystem::exists(d / "summary.json") && std::filesystem::exists(d / "run.h5") &&
         !std::filesystem::exists(d / "checkpoint.bin");
}

/// An ensemble folder (lfo-sim run --seeds … --out DIR): no config.toml of its own, members
/// DIR/seed-NNNN/ with one each. Returns the members in name order (empty: not an ensemble).
inline std::vector<std::filesystem::path> ensemble_members(const std::filesystem::path& d) {
  std::vector<std::filesystem::path> members;
  if (!std::filesystem::is_directory(d) || std::filesystem::exists(d / "config.toml")) return members;
  for (const auto& e : std::filesystem::directory_iterator(d))
    if (e.is_directory() && e.path().filename().string().rfind("seed-", 0) == 0 && std::filesystem::exists(e.path() / "config.toml"))
      members.push_back(e.path());
  std::sort(members.begin(), members.end());
  return members;
}

}  // namespace lfo::tools
