// Writing run.h5: groups and datasets without modification times (the same run
// gives the same bytes), each non-empty dataset one chunk with HDF5's Fletcher-32 checksum
// (issue #12.7), units and a description as attributes of every dataset. The observers write
// their groups through it (observe/observer.hpp); every HDF5 status is checked (lfo/base/h5.hpp).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "lfo/base/h5.hpp"

namespace lfo::sim::io {

/// An open group of the run file (the file itself is its root group).
class H5Group {
 public:
  H5Group(hid_t id, herr_t (*close)(hid_t), const char* what) : h_(id, close, what) {}
  /// The subgroup `name`, created (or opened, when an earlier writer created it).
  H5Group group(const char* name) const;
  void attr(const char* name, double value) const;
  void attr(const char* name, std::uint64_t value) const;
  void attr(const char* name, const std::string& value) const;
  /// A dataset of dims (row-major) from data; throws on a size mismatch.
  template <class T>
  void dataset(const char* name, const std::vector<T>& data, const std::vector<hsize_t>& dims, const char* units,
               const std::string& description) const;
  operator hid_t() const { return h_; }

 private:
  lfo::base::h5::Handle h_;
};

}  // namespace lfo::sim::io
