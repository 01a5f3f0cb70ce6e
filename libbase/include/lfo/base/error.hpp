// lfo's one exception hierarchy: every error lfo raises on bad input is an lfo::Error of a kind,
// whose message is the tools' one line (it names the key, the file or the flag and what is
// allowed). The tools map every lfo::Error to exit status 2 (bad input); the Python module maps
// each kind to a subclass of lfo.Error (docs/python.md). Anything else (std::bad_alloc, a failed
// write) is a runtime failure: exit status 1.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace lfo {

enum class ErrorKind {
  configuration,  ///< a config file, --set or a key set by name (lfo::sim::ConfigError)
  checkpoint,     ///< a checkpoint or final state that cannot be used (lfo::sim::io::CheckpointError)
  input,          ///< a flag, a folder or a file that is not what it should be (lfo::model::InputError, lfo::run::BadInput)
  sweep_spec,     ///< a sweep spec (lfo::run::SweepSpecError)
};

/// The kind's name as the docs and the Python module spell it ("configuration", …).
constexpr std::string_view to_string(ErrorKind k) {
  switch (k) {
    case ErrorKind::configuration: return "configuration";
    case ErrorKind::checkpoint: return "checkpoint";
    case ErrorKind::input: return "input";
    case ErrorKind::sweep_spec: return "sweep_spec";
  }
  return "input";
}

/// `s` on one line: a line break as \n (\r), any other control character as \xNN, tabs and
/// everything else as they are. An error message quotes what the user gave (a value, a path), and
/// a value holding a line break made a two-line error (issue #25 item 8).
inline std::string one_line(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if ((u < 0x20 && c != '\t') || u == 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      out += "\\x", out += kHex[u >> 4], out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

class Error : public std::runtime_error {
 public:
  /// The message is kept on one line (one_line): the tools print it as their one error line.
  Error(ErrorKind kind, const std::string& what) : std::runtime_error(one_line(what)), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace lfo
