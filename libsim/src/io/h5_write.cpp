#include "lfo/sim/io/h5_write.hpp"

#include <stdexcept>

namespace lfo::sim::io {
namespace {
using H5 = lfo::base::h5::Handle;
using lfo::base::h5::check;

template <class T>
hid_t native();
template <>
hid_t native<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t native<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
hid_t native<std::int64_t>() { return H5T_NATIVE_INT64; }
}  // namespace

H5Group H5Group::group(const char* name) const {
  if (H5Lexists(h_, name, H5P_DEFAULT) > 0) return H5Group(H5Gopen2(h_, name, H5P_DEFAULT), H5Gclose, "open a group");
  H5 gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "create property list");
  check(H5Pset_obj_track_times(gcpl, 0), "switch off time tracking");
  return H5Group(H5Gcreate2(h_, name, H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose, "create a group");
}

void H5Group::attr(const char* name, const std::string& value) const {
  // Variable-length UTF-8: h5py reads it as str.
  H5 type(H5Tcopy(H5T_C_S1), H5Tclose, "copy string type");
  check(H5Tset_size(type, H5T_VARIABLE), "size string type");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "set UTF-8");
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "create scalar space");
  H5 a(H5Acreate2(h_, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "create attribute");
  const char* text = value.c_str();
  check(H5Awrite(a, type, &text), "write attribute");
}

void H5Group::attr(const char* name, std::uint64_t value) const {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "create dataspace");
  H5 a(H5Acreate2(h_, name, H5T_NATIVE_UINT64, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "create attribute");
  check(H5Awrite(a, H5T_NATIVE_UINT64, &value), "write attribute");
}

void H5Group::attr(const char* name, double value) const {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "create scalar space");
  H5 a(H5Acreate2(h_, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "create attribute");
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "write attribute");
}

template <class T>
void H5Group::dataset(const char* name, const std::vector<T>& data, const std::vector<hsize_t>& dims, const char* units,
                      const std::string& description) const {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total != data.size()) throw std::logic_error(std::string("dataset ") + name + ": size mismatch");
  H5 space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "create dataspace");
  // No modification times in the object headers: the same run gives the same bytes.
  H5 dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "create property list");
  check(H5Pset_obj_track_times(dcpl, 0), "switch off time tracking");
  // Integrity (issue #12.7): each non-empty dataset is one chunk with HDF5's Fletcher-32
  // checksum, which every reader (h5py, lfo-model) verifies on read: a corrupted run.h5 fails
  // to read instead of giving silently wrong numbers.
  if (total > 0) {
    check(H5Pset_chunk(dcpl, static_cast<int>(dims.size()), dims.data()), "set the chunk");
    check(H5Pset_fletcher32(dcpl), "add the Fletcher-32 filter");
  }
  H5Group ds(H5Dcreate2(h_, name, native<T>(), space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose, "create dataset");
  if (total > 0) check(H5Dwrite(ds, native<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write dataset");
  ds.attr("units", std::string(units));
  ds.attr("description", description);
}

template void H5Group::dataset(const char*, const std::vector<double>&, const std::vector<hsize_t>&, const char*, const std::string&) const;
template void H5Group::dataset(const char*, const std::vector<std::int32_t>&, const std::vector<hsize_t>&, const char*, const std::string&) const;
template void H5Group::dataset(const char*, const std::vector<std::int64_t>&, const std::vector<hsize_t>&, const char*, const std::string&) const;

}  // namespace lfo::sim::io
