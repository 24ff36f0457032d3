#pragma once
// Hints that `address` will be read (or written) soon, so that its cache line is fetched while
// other work goes on (private to the library: the sparse TD system's look-ups and iLSTD's column
// walks); nothing where the compiler has no such builtin.

namespace lspi::detail {

inline void prefetch(const void* address) noexcept {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(address, 0);
#else
  (void)address;
#endif
}

inline void prefetch_for_write(const void* address) noexcept {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(address, 1);
#else
  (void)address;
#endif
}

}  // namespace lspi::detail
