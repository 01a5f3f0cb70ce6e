// Files are written atomically (lfo/base/files.hpp, shared with libmodel's tools): to a temporary
// name in the same folder, flushed, then renamed, so nothing half-written ever stands under its
// final name.
#pragma once

#include "lfo/base/files.hpp"

namespace lfo::sim::io {

using lfo::base::write_file_atomic;

}  // namespace lfo::sim::io
