// libsim's error types, in a header of their own so that no lower layer includes a higher one to
// throw (params.cpp throws ConfigError without the TOML parser's header).
#pragma once

#include <stdexcept>

namespace lfo::sim {

/// Bad input: one line that names the key, the value and the allowed range.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace lfo::sim
