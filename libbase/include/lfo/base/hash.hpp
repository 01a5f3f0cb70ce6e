// FNV-1a 64 (Fowler–Noll–Vo; http://www.isthe.com/chongo/tech/comp/fnv/): one hash for lfo's
// checksums (checkpoint.bin), ensemble keys, sweep-spec hashes and the engine's checksum test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace lfo::base {

/// The standard 64-bit offset basis.
inline constexpr std::uint64_t kFnv1aBasis = 14695981039346656037ull;
/// lfo's variant basis (one digit short of the standard one), kept only for final_state.bin
/// format 1, whose files were written with it.
inline constexpr std::uint64_t kFnv1aBasisLfo1 = 1469598103934665603ull;

/// Continues the hash `h` over n bytes at p.
inline std::uint64_t fnv1a(const void* p, std::size_t n, std::uint64_t h = kFnv1aBasis) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}
inline std::uint64_t fnv1a(std::string_view s, std::uint64_t h = kFnv1aBasis) { return fnv1a(s.data(), s.size(), h); }

/// 16 lower-case hex digits of a hash.
std::string hex16(std::uint64_t h);

}  // namespace lfo::base
