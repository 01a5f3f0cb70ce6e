# libbase: the small pieces both libsim and libmodel use (namespace lfo::base): one atomic file
# write, one owner of HDF5 handles and of HDF5's error stack, and one hash (FNV-1a). It depends on nothing of lfo.
add_library(lfo_base
  src/files.cpp
  src/h5.cpp
  src/hash.cpp
)
add_library(lfo::base ALIAS lfo_base)
set_target_properties(lfo_base PROPERTIES EXPORT_NAME base OUTPUT_NAME lfo_base)
target_include_directories(lfo_base PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lfo_base PUBLIC cxx_std_20)
# h5.hpp holds HDF5 ids (hid_t): users of lfo::base see HDF5's headers.
target_link_libraries(lfo_base PUBLIC HDF5::HDF5 PRIVATE $<BUILD_INTERFACE:lfo_warnings>)
lfo_enable_ipo(lfo_base LIBRARY)
