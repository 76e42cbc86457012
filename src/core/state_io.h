// A run's evolving state as bytes, for checkpoints. Each class names the members it evolves once,
// in a template transfer(self, archive) that the writer and the reader both walk, so what is
// saved and what is loaded cannot drift apart. The bytes are this build's memory layout: a
// checkpoint goes back into the build that wrote it (Run checks the commit), never to another
// machine or version, so nothing here converts byte order or sizes.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace saltation {

/// A checkpoint that cannot be read back: cut short, or not the state of this kind of run.
struct StateError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class StateWriter;
class StateReader;

// A class whose state is transferred member by member: it has save() and load().
template <class T>
concept SavedState = requires(const T& c, T& m, StateWriter& w, StateReader& r) {
  c.save(w);
  m.load(r);
};

class StateWriter {
 public:
  template <class... T>
  void operator()(const T&... fields) {
    (put(fields), ...);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put(const T& v) { raw(&v, sizeof v); }
  template <SavedState T>
  void put(const T& v) {
    v.save(*this);
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    raw(s.data(), s.size());
  }
  template <class T>
  void put(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    if constexpr (std::is_trivially_copyable_v<T>)
      raw(v.data(), v.size() * sizeof(T));
    else
      for (const T& item : v) put(item);
  }
  // Present or not: the reader's object must agree (both runs are built from one scene).
  template <class T>
  void put(const std::optional<T>& o) {
    put(static_cast<std::uint8_t>(o.has_value()));
    if (o) put(*o);
  }
  void raw(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }

  std::string bytes_;
};

class StateReader {
 public:
  /// Reads `bytes` (held by the caller); `what` names them in errors (a file).
  StateReader(std::string_view bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}

  template <class... T>
  void operator()(T&... fields) {
    (get(fields), ...);
  }
  /// True when every byte has been read.
  bool at_end() const { return at_ == bytes_.size(); }
  /// Throws StateError naming the source: "<what>: <why>".
  [[noreturn]] void fail(const std::string& why) const { throw StateError(what_ + ": " + why); }

 private:
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void get(T& v) { raw(&v, sizeof v); }
  template <SavedState T>
  void get(T& v) {
    v.load(*this);
  }
  void get(std::string& s) {
    s.resize(size(1));
    raw(s.data(), s.size());
  }
  template <class T>
  void get(std::vector<T>& v) {
    v.resize(size(std::is_trivially_copyable_v<T> ? sizeof(T) : 1));
    if constexpr (std::is_trivially_copyable_v<T>)
      raw(v.data(), v.size() * sizeof(T));
    else
      for (T& item : v) get(item);
  }
  template <class T>
  void get(std::optional<T>& o) {
    std::uint8_t present = 0;
    get(present);
    if (static_cast<bool>(present) != o.has_value())
      fail(present ? "it holds a part (wind, fluid) this run does not have"
                   : "it lacks a part (wind, fluid) this run has");
    if (o) get(*o);
  }
  // A length, checked against the bytes left (each item takes at least `item` bytes).
  std::size_t size(std::size_t item) {
    std::uint64_t n = 0;
    get(n);
    if (n > (bytes_.size() - at_) / item) fail("cut short (a length runs past the end)");
    return static_cast<std::size_t>(n);
  }
  void raw(void* p, std::size_t n) {
    if (n > bytes_.size() - at_) fail("cut short");
    if (n > 0) std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }

  std::string_view bytes_;
  std::string what_;
  std::size_t at_ = 0;
};

}  // namespace saltation
