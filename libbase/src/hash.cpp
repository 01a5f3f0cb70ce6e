#include "lfo/base/hash.hpp"

#include <cstdio>

namespace lfo::base {

std::string hex16(std::uint64_t h) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace lfo::base
