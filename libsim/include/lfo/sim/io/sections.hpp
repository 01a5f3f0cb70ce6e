// Named, typed sections: the checkpoint's payload (docs/file-formats.md, checkpoint format 9).
//
// Each section is a name ("engine.k.r", "series.z_cm"), an element type ("f64", "i32", "u64",
// "f64x3", …), an element count and the elements. State is written as arrays of plain numbers,
// one per field, never as a copy of a C++ record: a change to the engine's record layout (a field
// moved, a record split for speed) reads the same checkpoint, and a section that is missing or
// has another type is refused with a line that names it.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "lfo/sim/io/blob.hpp"
#include "lfo/sim/vec3.hpp"

namespace lfo::sim::io {

/// The element type of a section, by name: plain numbers and 3-vectors only.
template <class T>
constexpr std::string_view section_type() {
  if constexpr (std::is_same_v<T, double>) return "f64";
  else if constexpr (std::is_same_v<T, std::int32_t>) return "i32";
  else if constexpr (std::is_same_v<T, std::uint32_t>) return "u32";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "i64";
  else if constexpr (std::is_same_v<T, std::uint64_t>) return "u64";
  else if constexpr (std::is_same_v<T, std::uint8_t>) return "u8";
  else if constexpr (std::is_same_v<T, char>) return "char";
  else if constexpr (std::is_same_v<T, Vec3>) return "f64x3";
  else static_assert(sizeof(T) == 0, "a checkpoint section holds plain numbers or Vec3");
}

class SectionWriter {
 public:
  template <class T>
  void put(std::string_view name, const std::vector<T>& v) {
    w_.put(std::string(name));
    w_.put(std::string(section_type<T>()));
    w_.put_bytes(v.data(), v.size() * sizeof(T));  // read back as the section's bytes
  }
  template <class T>
  void put(std::string_view name, const T& x) {
    put(name, std::vector<T>{x});
  }
  void put(std::string_view name, const std::string& s) { put(name, std::vector<char>(s.begin(), s.end())); }
  const std::vector<unsigned char>& bytes() const { return w_.bytes(); }

 private:
  BlobWriter w_;
};

/// Reads every section of a payload up front (refusing duplicates and truncation); `get` then
/// checks the name and the type. Unknown sections are ignored (a later writer may add some).
class SectionReader {
 public:
  SectionReader(const unsigned char* data, std::size_t size) {
    BlobReader r(data, size);
    while (!r.done()) {
      std::string name, type;
      r.get(name), r.get(type);
      Entry e{type, {}};
      r.get(e.bytes);
      if (!sections_.emplace(name, std::move(e)).second) throw std::runtime_error("checkpoint section '" + name + "' appears twice");
    }
  }
  bool has(std::string_view name) const { return sections_.count(std::string(name)) > 0; }

  template <class T>
  void get(std::string_view name, std::vector<T>& v) const {
    const Entry& e = entry(name, section_type<T>());
    if (e.bytes.size() % sizeof(T) != 0) throw std::runtime_error("checkpoint section '" + std::string(name) + "' is truncated");
    v.resize(e.bytes.size() / sizeof(T));
    if (!v.empty()) std::memcpy(v.data(), e.bytes.data(), e.bytes.size());
  }
  template <class T>
  void get(std::string_view name, T& x) const {
    std::vector<T> v;
    get(name, v);
    if (v.size() != 1) throw std::runtime_error("checkpoint section '" + std::string(name) + "' holds " + std::to_string(v.size()) + " values, expected 1");
    x = v[0];
  }
  void get(std::string_view name, std::string& s) const {
    std::vector<char> v;
    get(name, v);
    s.assign(v.begin(), v.end());
  }

 private:
  struct Entry {
    std::string type;
    std::vector<unsigned char> bytes;
  };
  const Entry& entry(std::string_view name, std::string_view type) const {
    const auto it = sections_.find(std::string(name));
    if (it == sections_.end()) throw std::runtime_error("checkpoint has no section '" + std::string(name) + "'");
    if (it->second.type != type)
      throw std::runtime_error("checkpoint section '" + std::string(name) + "' holds " + it->second.type + ", expected " + std::string(type));
    return it->second;
  }
  std::map<std::string, Entry> sections_;
};

/// One member of every record, as an array (the checkpoint holds arrays, not C++ records).
template <class R, class M>
std::vector<M> member_values(const std::vector<R>& records, M R::*member) {
  std::vector<M> out;
  out.reserve(records.size());
  for (const R& x : records) out.push_back(x.*member);
  return out;
}

/// Sets one member of every record from an array of the same length; throws otherwise.
template <class R, class M>
void set_member_values(std::vector<R>& records, M R::*member, const std::vector<M>& values, const std::string& what) {
  if (values.size() != records.size())
    throw std::runtime_error("checkpoint state is inconsistent: " + what + " holds " + std::to_string(values.size()) + " entries for " +
                             std::to_string(records.size()));
  for (std::size_t i = 0; i < records.size(); ++i) records[i].*member = values[i];
}

/// A member of a record type and the suffix of its section.
template <class R, class M>
struct Member {
  const char* suffix;
  M R::*ptr;
};

/// Records as one section per member, NAME + suffix (a record's layout is not the format).
template <class R, class M, std::size_t K>
void put_records(SectionWriter& w, const std::string& name, const std::vector<R>& records, const Member<R, M> (&members)[K]) {
  for (const Member<R, M>& m : members) w.put(name + m.suffix, member_values(records, m.ptr));
}

/// The records put_records wrote; every member's section must hold as many entries as the first.
template <class R, class M, std::size_t K>
std::vector<R> get_records(const SectionReader& r, const std::string& name, const Member<R, M> (&members)[K]) {
  std::vector<R> records;
  for (const Member<R, M>& m : members) {
    std::vector<M> v;
    r.get(name + m.suffix, v);
    if (&m == members) records.resize(v.size());
    set_member_values(records, m.ptr, v, name + m.suffix);
  }
  return records;
}

}  // namespace lfo::sim::io
