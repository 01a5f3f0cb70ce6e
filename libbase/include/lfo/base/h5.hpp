// HDF5 (C API) for lfo: handles that close themselves, one status check, and HDF5's error stack
// kept off stderr (every status is checked and becomes one line of lfo's own). The run.h5
// writer (libsim) and reader (libmodel) both use these.
#pragma once

#include <hdf5.h>

#include <string>

namespace lfo::base::h5 {

/// Owns one HDF5 id and closes it with its closer (H5Fclose, H5Dclose, …) when it goes.
class Handle {
 public:
  /// Throws std::runtime_error("HDF5: cannot WHAT") for a negative (failed) id.
  Handle(hid_t id, herr_t (*close)(hid_t), const char* what);
  /// A handle that may be invalid (a probe: test valid() before use).
  static Handle probe(hid_t id, herr_t (*close)(hid_t)) { return Handle(id, close); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  bool valid() const { return id_ >= 0; }
  operator hid_t() const { return id_; }

 private:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Throws std::runtime_error("HDF5: cannot WHAT") when st < 0.
void check(herr_t st, const char* what);

/// Turns off HDF5's automatic error printing (its HDF5-DIAG stack on stderr) for this process.
void silence_errors();

}  // namespace lfo::base::h5
