#pragma once
// The state of a run as named binary fields, for checkpoints and saved
// spun-up states (src/io/checkpoint.hpp writes them to disk). Each class
// lists its fields once, in one template that both saves and loads:
//
//   template <class Archive, class Self> static void state_fields(Archive& ar, Self& s) {
//     ar.field("time_s", s.time_s_);
//     ar.field("positions_m", s.x_);
//   }
//   void save_state(state::Writer& w) const { state_fields(w, *this); }
//   void load_state(state::Reader& r) { state_fields(r, *this); }
//
// so the two can never disagree on the order. A field is its name, the size
// of one element, the element count and the raw bytes: a restored run is the
// saved one bit for bit. The reader checks each name and element size and
// refuses a mismatch (a checkpoint of another build or another config).
// Not an interchange format: the same pfwheel build writes and reads it
// (run.h5 is for everything else).
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace pfw::state {

class Writer;
// Whether T lists its own fields (save_state(Writer&) const): vectors of
// such objects are saved element by element.
template <class T, class = void> struct has_state : std::false_type {};
template <class T>
struct has_state<T, std::void_t<decltype(std::declval<const T&>().save_state(std::declval<Writer&>()))>>
    : std::true_type {};

// A checkpoint that does not fit the run it is loaded into.
class MismatchError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class Writer {
public:
  template <class T>
  void field(const std::string& name, const T& v) {
    if constexpr (is_vector<T>::value) {
      using E = typename T::value_type;
      if constexpr (is_vector<E>::value || std::is_same_v<E, std::string>) {
        field(name + "/count", static_cast<std::uint64_t>(v.size()));
        for (std::size_t i = 0; i < v.size(); ++i) field(name + "[" + std::to_string(i) + "]", v[i]);
      } else if constexpr (has_state<E>::value) {
        field(name + "/count", static_cast<std::uint64_t>(v.size()));
        for (std::size_t i = 0; i < v.size(); ++i) object(name + "[" + std::to_string(i) + "]", v[i]);
      } else {
        static_assert(std::is_trivially_copyable_v<E>, "vector elements must be trivially copyable");
        raw(name, sizeof(E), v.size(), v.data());
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      raw(name, 1, v.size(), v.data());
    } else {
      static_assert(std::is_trivially_copyable_v<T>, "fields must be trivially copyable (or vectors, strings)");
      raw(name, sizeof(T), 1, &v);
    }
  }
  // A nested object with its own state_fields (a name prefix for its fields).
  template <class T>
  void object(const std::string& prefix, const T& obj) {
    const std::string outer = prefix_;
    prefix_ = outer + prefix + ".";
    obj.save_state(*this);
    prefix_ = outer;
  }
  const std::string& bytes() const { return out_; }
  // The bytes, moved out (a full wheel's state is tens of MB: no copy).
  std::string take() { return std::move(out_); }

private:
  template <class T> struct is_vector : std::false_type {};
  template <class E, class A> struct is_vector<std::vector<E, A>> : std::true_type {};

  template <class U>
  void put(const U& u) { out_.append(reinterpret_cast<const char*>(&u), sizeof(U)); }
  void raw(const std::string& name, std::size_t elem, std::size_t count, const void* data) {
    const std::string full = prefix_ + name;
    put(static_cast<std::uint32_t>(full.size()));
    out_ += full;
    put(static_cast<std::uint32_t>(elem));
    put(static_cast<std::uint64_t>(count));
    if (count > 0) out_.append(static_cast<const char*>(data), elem * count);
  }
  std::string out_, prefix_;
};

class Reader {
public:
  // `source` names the file in messages.
  Reader(std::string_view bytes, std::string source) : in_(bytes), source_(std::move(source)) {}

  template <class T>
  void field(const std::string& name, T& v) {
    if constexpr (is_vector<T>::value) {
      using E = typename T::value_type;
      if constexpr (is_vector<E>::value || std::is_same_v<E, std::string> || has_state<E>::value) {
        std::uint64_t n = 0;
        field(name + "/count", n);
        if (n > (in_.size() - at_)) fail(name, "a count larger than the file");
        v.resize(static_cast<std::size_t>(n));
        for (std::size_t i = 0; i < v.size(); ++i) {
          const std::string item = name + "[" + std::to_string(i) + "]";
          if constexpr (has_state<E>::value) object(item, v[i]);
          else field(item, v[i]);
        }
      } else {
        const std::uint64_t n = header(name, sizeof(E));
        v.resize(static_cast<std::size_t>(n));
        take(name, v.data(), sizeof(E) * n);
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      const std::uint64_t n = header(name, 1);
      v.resize(static_cast<std::size_t>(n));
      take(name, v.data(), n);
    } else {
      if (header(name, sizeof(T)) != 1) fail(name, "not one value");
      take(name, &v, sizeof(T));
    }
  }
  template <class T>
  void object(const std::string& prefix, T& obj) {
    const std::string outer = prefix_;
    prefix_ = outer + prefix + ".";
    obj.load_state(*this);
    prefix_ = outer;
  }
  bool at_end() const { return at_ == in_.size(); }

private:
  template <class T> struct is_vector : std::false_type {};
  template <class E, class A> struct is_vector<std::vector<E, A>> : std::true_type {};

  [[noreturn]] void fail(const std::string& name, const std::string& what) const {
    throw MismatchError(source_ + ": state field '" + prefix_ + name + "': " + what +
                        " (a checkpoint of another pfwheel build or another config)");
  }
  template <class U>
  U get(const std::string& name) {
    U u;
    if (in_.size() - at_ < sizeof(U)) fail(name, "the file ends early");
    std::memcpy(&u, in_.data() + at_, sizeof(U));
    at_ += sizeof(U);
    return u;
  }
  std::uint64_t header(const std::string& name, std::size_t elem) {
    const std::string full = prefix_ + name;
    const auto len = get<std::uint32_t>(name);
    if (in_.size() - at_ < len) fail(name, "the file ends early");
    const std::string found(in_.substr(at_, len));
    at_ += len;
    if (found != full) fail(name, "found '" + found + "' in its place");
    const auto e = get<std::uint32_t>(name);
    if (e != elem) fail(name, "elements of " + std::to_string(e) + " bytes, expected " + std::to_string(elem));
    const auto n = get<std::uint64_t>(name);
    if (elem > 0 && n > (in_.size() - at_) / elem) fail(name, "more data than the file holds");
    return n;
  }
  void take(const std::string& name, void* dst, std::size_t bytes) {
    if (in_.size() - at_ < bytes) fail(name, "the file ends early");
    if (bytes > 0) std::memcpy(dst, in_.data() + at_, bytes);
    at_ += bytes;
  }
  std::string_view in_;  // the caller keeps the bytes alive
  std::string source_, prefix_;
  std::size_t at_ = 0;
};

}  // namespace pfw::state
