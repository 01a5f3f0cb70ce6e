#include "lfo/base/files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace lfo::base {

std::filesystem::path temporary_path(const std::filesystem::path& path) {
  // The process id keeps two processes writing one file (shards of a sweep refreshing its
  // manifest) off each other's temporary file; the last rename wins, whole.
  std::string name(1, '.');  // built piecewise: GCC 12 warns falsely (-Wrestrict) on "." + string
  name.append(path.filename().string()).append(".").append(std::to_string(::getpid())).append(".tmp");
  return path.parent_path() / name;
}

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path tmp = temporary_path(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path.string() + ": cannot write (" + tmp.string() + ": " + std::strerror(errno) + ")");
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() && std::fflush(f) == 0 &&
                  ::fsync(fileno(f)) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    const int why = ok ? errno : err;
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": write failed (" + std::strerror(why) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot rename into place: " + ec.message());
  }
}

}  // namespace lfo::base
