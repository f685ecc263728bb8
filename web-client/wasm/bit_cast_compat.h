#pragma once

// Force-included (-include) by the em++ build only: Debian's emscripten 3.1.6 ships a libc++
// without std::bit_cast (C++20), which the core uses to hash and compare vertex positions by
// their bits. Clang's builtin is the same operation; GCC and newer libc++ define the real one.

#include <bit>

#if !defined(__cpp_lib_bit_cast)
namespace std {
template <class To, class From>
constexpr To bit_cast(const From& from) noexcept {
  return __builtin_bit_cast(To, from);
}
}  // namespace std
#endif
