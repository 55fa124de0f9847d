// Cache-line prefetches of the draw path's stages.
#pragma once

#include <cstddef>
#include <cstdint>

namespace softvk {

// Asks for the cache lines of [p, p + bytes).
inline void prefetchLines(const void* p, size_t bytes) {
  const auto first = reinterpret_cast<uintptr_t>(p);
  for (uintptr_t line = first & ~uintptr_t{63}; line < first + bytes; line += 64) {
    __builtin_prefetch(reinterpret_cast<const void*>(line));
  }
}

// Asks for the cache lines of [base + offset, base + offset + bytes) for
// writing (PREFETCHW on x86: the line comes exclusive, so the store that
// follows does not wait for another core to give up its copy). The address
// may be past the end of base's allocation: it is formed as an integer,
// and a prefetch never faults.
inline void prefetchForWrite(const void* base, size_t offset, size_t bytes) {
  const uintptr_t first = reinterpret_cast<uintptr_t>(base) + offset;
  for (uintptr_t line = first & ~uintptr_t{63}; line < first + bytes; line += 64) {
#if defined(__x86_64__) || defined(__i386__)
    asm volatile("prefetchw %0" : : "m"(*reinterpret_cast<const char*>(line)));
#else
    __builtin_prefetch(reinterpret_cast<const void*>(line), 1);
#endif
  }
}

}  // namespace softvk
