// malloc, calloc and realloc replaced by counting ones (glibc's __libc_* underneath), so every
// allocation counts: operator new's and Eigen's. Include it in exactly one source of an
// executable; `g_mallocs` is the count so far, `t_mallocs` the calling thread's.
#pragma once

#include <atomic>
#include <cstddef>

inline std::atomic<long> g_mallocs{0};
inline thread_local long t_mallocs = 0;

extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t n);
void* malloc(std::size_t n) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  ++t_mallocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  ++t_mallocs;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  ++t_mallocs;
  return __libc_realloc(p, n);
}
}
