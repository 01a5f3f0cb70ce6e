// Files are written atomically: to a temporary name in the same folder (".NAME.PID.tmp"), flushed and
// fsync'ed, then renamed, so nothing half-written ever stands under its final name and a crash
// leaves either the old file or the new one. libsim (run folders, checkpoints) and libmodel's
// tools (spectra, tables) write through this one function.
#pragma once

#include <filesystem>
#include <string_view>

namespace lfo::base {

/// The temporary name write_file_atomic uses for `path`: ".NAME.PID.tmp" beside it (PID: this
/// process's id, so that two processes writing one file never share a temporary file).
std::filesystem::path temporary_path(const std::filesystem::path& path);

/// Writes `content` to `path` atomically; throws std::runtime_error naming the path and the
/// system's reason on failure, and leaves no temporary file behind.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

}  // namespace lfo::base
