// A byte buffer for checkpoints: trivially copyable values and vectors of them, in order.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lfo/base/hash.hpp"

namespace lfo::sim::io {

class BlobWriter {
 public:
  template <class T>
  void put(const T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const unsigned char*>(&x);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<std::uint64_t>(v.size()));
    if (v.empty()) return;  // an empty vector's data() may be null
    const auto* p = reinterpret_cast<const unsigned char*>(v.data());
    bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
  }
  /// n bytes from p, with their count first (read back as a std::vector<unsigned char>).
  void put_bytes(const void* p, std::size_t n) {
    put(static_cast<std::uint64_t>(n));
    if (n == 0) return;
    const auto* b = static_cast<const unsigned char*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  const std::vector<unsigned char>& bytes() const { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

class BlobReader {
 public:
  BlobReader(const unsigned char* data, std::size_t size) : p_(data), end_(data + size) {}
  template <class T>
  void get(T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    std::memcpy(&x, p_, sizeof(T));
    p_ += sizeof(T);
  }
  template <class T>
  void get(std::vector<T>& v) {
    std::uint64_t n = 0;
    get(n);
    if (n > static_cast<std::uint64_t>(end_ - p_) / (sizeof(T) ? sizeof(T) : 1)) throw std::runtime_error("checkpoint truncated");
    v.resize(n);
    if (n == 0) return;  // memcpy to an empty vector's null data() is undefined
    need(n * sizeof(T));
    std::memcpy(v.data(), p_, n * sizeof(T));
    p_ += n * sizeof(T);
  }
  void get(std::string& s) {
    std::uint64_t n = 0;
    get(n);
    need(n);
    s.assign(reinterpret_cast<const char*>(p_), n);
    p_ += n;
  }
  bool done() const { return p_ == end_; }

 private:
  void need(std::size_t n) const {
    if (static_cast<std::size_t>(end_ - p_) < n) throw std::runtime_error("checkpoint truncated");
  }
  const unsigned char* p_;
  const unsigned char* end_;
};

/// The checksum of a framed file's payload: FNV-1a 64 (lfo/base/hash.hpp), with the standard
/// offset basis for checkpoints (format 9 on) and lfo's variant for final_state.bin format 1.
inline std::uint64_t checksum(const unsigned char* data, std::size_t n, std::uint64_t basis = lfo::base::kFnv1aBasis) {
  return lfo::base::fnv1a(data, n, basis);
}

}  // namespace lfo::sim::io
