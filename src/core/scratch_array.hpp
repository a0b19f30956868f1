#pragma once
// A fixed-size scratch array whose elements are left unconstructed until
// written: the wall pass runs per particle at a wall, every step, and
// default-constructing its hit and slot arrays (the kernels' structs zero
// their members) cost a kilobyte of stores per call, more than its contacts.
// Storage of unsigned char implicitly creates the objects written into it
// (C++20, P0593) for types like these: trivially copyable and destructible.
// Read an element only after writing it.
#include <cstddef>
#include <type_traits>

namespace pfw {

template <class T, std::size_t N>
class ScratchArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);
  alignas(T) unsigned char raw_[sizeof(T) * N];

public:
  T* data() { return reinterpret_cast<T*>(raw_); }
  T& operator[](int i) { return data()[i]; }
};

}  // namespace pfw
