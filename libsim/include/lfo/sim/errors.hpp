// libsim's error types, in a header of their own so that no lower layer includes a higher one to
// throw (params.cpp throws ConfigError without the TOML parser's header).
#pragma once

#include <string>

#include "lfo/base/error.hpp"

namespace lfo::sim {

/// Bad input: one line that names the key, the value and the allowed range.
class ConfigError : public lfo::Error {
 public:
  explicit ConfigError(const std::string& what) : lfo::Error(lfo::ErrorKind::configuration, what) {}
};

}  // namespace lfo::sim
