#pragma once
// Counts calls of the global operator new while counting is switched on (AllocationCount), for
// the tests that nothing allocates in the simulator's step loop. The replacement functions may
// not be inline, so exactly one translation unit of a test program includes this header
// (tests/<folder>/test_no_alloc.cpp). Sanitizer builds keep their own allocator (its reports are
// the point of those builds): there the header defines nothing and kAllocationCounting is false.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace nadir::testing {

#if defined(NADIR_SANITIZER_BUILD)
inline constexpr bool kAllocationCounting = false;
#else
inline constexpr bool kAllocationCounting = true;
#endif

inline std::atomic<bool> g_count_allocations{false};
inline std::atomic<long> g_allocations{0};

/// Counts operator new calls (any thread) from construction to count(); one at a time.
class AllocationCount {
 public:
  AllocationCount() {
    g_allocations.store(0);
    g_count_allocations.store(true);
  }
  ~AllocationCount() { g_count_allocations.store(false); }
  long count() const { return g_allocations.load(); }
  AllocationCount(const AllocationCount&) = delete;
  AllocationCount& operator=(const AllocationCount&) = delete;
};

}  // namespace nadir::testing

#if !defined(NADIR_SANITIZER_BUILD)
namespace nadir::testing::detail {
inline void* counted_alloc(std::size_t n, std::size_t align) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (n == 0) n = 1;
  void* p = align > alignof(std::max_align_t)
                ? std::aligned_alloc(align, (n + align - 1) / align * align)
                : std::malloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace nadir::testing::detail

void* operator new(std::size_t n) { return nadir::testing::detail::counted_alloc(n, 0); }
void* operator new[](std::size_t n) { return nadir::testing::detail::counted_alloc(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) {
  return nadir::testing::detail::counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return nadir::testing::detail::counted_alloc(n, static_cast<std::size_t>(a));
}
// GCC sees free() on memory from operator new; here operator new is counted_alloc, i.e. malloc.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif
