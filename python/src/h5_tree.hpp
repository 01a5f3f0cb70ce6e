// run.h5 as nested Python dicts: every group a dict, every dataset a numpy array read straight into
// the array's own buffer (no intermediate copy), every attribute a Python value; units and
// descriptions under "_units" and "_descriptions" keyed by the dataset's path ("series/z_cm").
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <filesystem>
#include <string>
#include <vector>

#include "lfo/base/h5.hpp"
#include "lfo/model/models.hpp"

namespace lfo::python {

namespace py = pybind11;
namespace h5 = lfo::base::h5;

inline py::object read_attribute(hid_t attr) {
  const h5::Handle type(H5Aget_type(attr), H5Tclose, "get an attribute's type");
  const h5::Handle space(H5Aget_space(attr), H5Sclose, "get an attribute's space");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  const H5T_class_t cls = H5Tget_class(type);
  if (cls == H5T_STRING) {
    if (H5Tis_variable_str(type) > 0) {
      char* s = nullptr;
      const h5::Handle mem(H5Tget_native_type(type, H5T_DIR_ASCEND), H5Tclose, "get a string type");
      h5::check(H5Aread(attr, mem, &s), "read a string attribute");
      std::string out = s ? s : "";
      H5free_memory(s);
      return py::str(out);
    }
    std::string buf(H5Tget_size(type), '\0');
    h5::check(H5Aread(attr, type, buf.data()), "read a string attribute");
    while (!buf.empty() && buf.back() == '\0') buf.pop_back();
    return py::str(buf);
  }
  if (cls == H5T_INTEGER) {
    std::vector<long long> v(static_cast<std::size_t>(n));
    h5::check(H5Aread(attr, H5T_NATIVE_LLONG, v.data()), "read an integer attribute");
    if (n == 1) return py::int_(v[0]);
    return py::array_t<long long>(static_cast<py::ssize_t>(v.size()), v.data());
  }
  if (cls == H5T_FLOAT) {
    std::vector<double> v(static_cast<std::size_t>(n));
    h5::check(H5Aread(attr, H5T_NATIVE_DOUBLE, v.data()), "read a float attribute");
    if (n == 1) return py::float_(v[0]);
    return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
  }
  return py::none();
}

inline py::dict read_attributes(hid_t obj) {
  py::dict d;
  H5O_info_t info;
  h5::check(H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS), "get an object's attributes");
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    const h5::Handle a(H5Aopen_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "open an attribute");
    const ssize_t len = H5Aget_name(a, 0, nullptr);
    std::string name(static_cast<std::size_t>(len), '\0');
    H5Aget_name(a, static_cast<std::size_t>(len) + 1, name.data());
    d[py::str(name)] = read_attribute(a);
  }
  return d;
}

inline py::array read_dataset(hid_t ds) {
  const h5::Handle type(H5Dget_type(ds), H5Tclose, "get a dataset's type");
  const h5::Handle space(H5Dget_space(ds), H5Sclose, "get a dataset's space");
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  std::vector<py::ssize_t> shape(dims.begin(), dims.end());
  if (H5Tget_class(type) == H5T_INTEGER) {
    const bool narrow = H5Tget_size(type) <= 4;
    if (narrow) {
      py::array_t<std::int32_t> a(shape);
      h5::check(H5Dread(ds, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.mutable_data()), "read a dataset");
      return a;
    }
    py::array_t<std::int64_t> a(shape);
    h5::check(H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.mutable_data()), "read a dataset");
    return a;
  }
  py::array_t<double> a(shape);
  h5::check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.mutable_data()), "read a dataset");
  return a;
}

/// Every object's path and type, in name order (a group before its members). No Python call and
/// no exception inside HDF5's callback: the tree is built after the visit.
struct Link {
  std::string path;
  H5O_type_t type;
};
inline herr_t collect_link(hid_t group, const char* name, const H5L_info_t*, void* data) {
  H5O_info_t info;
  if (H5Oget_info_by_name2(group, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return -1;
  static_cast<std::vector<Link>*>(data)->push_back({name, info.type});
  return 0;
}

/// The whole of run.h5. InputError (lfo.InputError) when the file cannot be read.
inline py::dict read_h5_tree(const std::filesystem::path& file) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw lfo::model::InputError(file.string() + ": cannot open (not an HDF5 file?)");
  const h5::Handle fh(f, H5Fclose, "open run.h5");
  std::vector<Link> links;
  if (H5Lvisit(fh, H5_INDEX_NAME, H5_ITER_INC, collect_link, &links) < 0) throw lfo::model::InputError(file.string() + ": cannot read its groups");
  py::dict root, units, descriptions;
  root["_attrs"] = read_attributes(fh);
  for (const Link& l : links) {
    // The parent dict of this path ("profiles/lab/z" → root["profiles"]["lab"]).
    py::dict parent = root;
    std::size_t start = 0;
    for (std::size_t slash; (slash = l.path.find('/', start)) != std::string::npos; start = slash + 1)
      parent = parent[py::str(l.path.substr(start, slash - start))].cast<py::dict>();
    const std::string leaf = l.path.substr(start);
    const h5::Handle obj(H5Oopen(fh, l.path.c_str(), H5P_DEFAULT), H5Oclose, "open an object of run.h5");
    const py::dict attrs = read_attributes(obj);
    if (l.type == H5O_TYPE_GROUP) {
      py::dict g;
      if (py::len(attrs) > 0) g["_attrs"] = attrs;
      parent[py::str(leaf)] = g;
    } else if (l.type == H5O_TYPE_DATASET) {
      parent[py::str(leaf)] = read_dataset(obj);
      if (attrs.contains("units")) units[py::str(l.path)] = attrs["units"];
      if (attrs.contains("description")) descriptions[py::str(l.path)] = attrs["description"];
    }
  }
  root["_units"] = units;
  root["_descriptions"] = descriptions;
  return root;
}

}  // namespace lfo::python
