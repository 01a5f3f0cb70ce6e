// Files are written atomically: to a temporary name in the same folder, flushed, then renamed,
// so nothing half-written ever stands under its final name.
#pragma once

#include <filesystem>
#include <string_view>

namespace lfo::sim::io {

/// Writes `content` to `path` atomically; throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

}  // namespace lfo::sim::io
