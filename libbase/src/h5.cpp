#include "lfo/base/h5.hpp"

#include <stdexcept>

namespace lfo::base::h5 {

Handle::Handle(hid_t id, herr_t (*close)(hid_t), const char* what) : id_(id), close_(close) {
  if (id_ < 0) throw std::runtime_error(std::string("HDF5: cannot ") + what);
}

void check(herr_t st, const char* what) {
  if (st < 0) throw std::runtime_error(std::string("HDF5: cannot ") + what);
}

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

}  // namespace lfo::base::h5
