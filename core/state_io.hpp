#pragma once
// Checkpoint serialisation: named, sized binary records in one byte string, read back in the
// same order with every name and size checked, so a checkpoint can only be restored into a
// run set up identically (the same particles, grid or mesh, dt and outputs). Values are the
// raw bytes of this machine's doubles and integers: resuming is bitwise, and a checkpoint is
// for the machine type that wrote it (little-endian x86-64 here).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace hpmseis {

class StateWriter {
 public:
  StateWriter() = default;
  /// Continues after `prefix` (records written by another StateWriter).
  explicit StateWriter(std::string prefix) : out_(std::move(prefix)) {}
  /// A fixed-size value (double, integer, POD struct).
  template <class T>
  void value(const std::string& name, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    header(name, 'v', sizeof(T), 1);
    raw(&v, sizeof(T));
  }
  /// An array of trivially copyable elements.
  template <class T>
  void array(const std::string& name, const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    header(name, 'a', sizeof(T), v.size());
    raw(v.data(), sizeof(T) * v.size());
  }
  void text(const std::string& name, const std::string& s) {
    header(name, 's', 1, s.size());
    raw(s.data(), s.size());
  }
  const std::string& bytes() const { return out_; }
  /// Hands the bytes over (no copy of a large state).
  std::string take() { return std::move(out_); }

 private:
  void header(const std::string& name, char kind, std::size_t elem, std::size_t count) {
    const auto len = static_cast<std::uint32_t>(name.size());
    raw(&len, sizeof len);
    raw(name.data(), name.size());
    out_.push_back(kind);
    const auto e = static_cast<std::uint32_t>(elem);
    const auto c = static_cast<std::uint64_t>(count);
    raw(&e, sizeof e);
    raw(&c, sizeof c);
  }
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string out_;
};

/// Reads what a StateWriter wrote; a record with another name, kind or size throws InputError
/// naming `source` (the checkpoint file) and the record.
class StateReader {
 public:
  StateReader(const std::string& bytes, std::string source)
      : in_(bytes), source_(std::move(source)) {}

  template <class T>
  void value(const std::string& name, T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    expect(name, 'v', sizeof(T), 1, false);
    raw(&v, sizeof(T));
  }
  /// Reads into `v`: with `resize` it takes the stored length, otherwise the stored length
  /// must equal v.size() (an array whose size the set-up fixed).
  template <class T>
  void array(const std::string& name, std::vector<T>& v, bool resize = false) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t n = expect(name, 'a', sizeof(T), v.size(), resize);
    if (resize) v.resize(n);
    raw(v.data(), sizeof(T) * n);
  }
  void text(const std::string& name, std::string& s) {
    const std::size_t n = expect(name, 's', 1, 0, true);
    s.resize(n);
    raw(s.data(), n);
  }
  /// Reads a value and requires it to equal `current` (a fingerprint of the set-up);
  /// `what` says what differs, for the message.
  template <class T>
  void same(const std::string& name, const T& current, const std::string& what) {
    T stored{};
    value(name, stored);
    if (std::memcmp(&stored, &current, sizeof(T)) != 0) mismatch(what + " differs");
  }
  bool at_end() const { return pos_ == in_.size(); }

 /// Throws the InputError of a checkpoint that does not fit this run.
  [[noreturn]] void mismatch(const std::string& what) const {
    throw InputError(source_ + ": " + what +
                     "; the checkpoint does not belong to this set-up (the scene, its files or the "
                     "hpmseis version changed since it was written), so the run cannot be resumed");
  }

 private:
  std::size_t expect(const std::string& name, char kind, std::size_t elem, std::size_t count,
                     bool any_count) {
    std::uint32_t len = 0;
    raw(&len, sizeof len);
    if (len > 256 || pos_ + len > in_.size()) mismatch("damaged record before '" + name + "'");
    const std::string got(in_.data() + pos_, len);
    pos_ += len;
    char k = 0;
    std::uint32_t e = 0;
    std::uint64_t c = 0;
    raw(&k, 1);
    raw(&e, sizeof e);
    raw(&c, sizeof c);
    if (got != name || k != kind || e != elem)
      mismatch("record '" + got + "' found where '" + name + "' was expected");
    if (!any_count && c != count)
      mismatch("'" + name + "' holds " + std::to_string(c) + " values, this run has " +
               std::to_string(count));
    if (c > (in_.size() - pos_) / (elem ? elem : 1)) mismatch("'" + name + "' is truncated");
    return static_cast<std::size_t>(c);
  }
  void raw(void* p, std::size_t n) {
    if (n > in_.size() - pos_) mismatch("the file is truncated");
    if (n) std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }
  const std::string& in_;
  std::string source_;
  std::size_t pos_ = 0;
};

/// FNV-1a 64-bit hash (checkpoint integrity and set-up fingerprints).
inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace hpmseis
