// Vectors for large, freshly filled arrays. Blocks of 2 MiB or more are placed on 2 MiB
// boundaries and marked for transparent huge pages (the kernel's "madvise" mode, the default
// here, grants them only if asked): first touch then takes one page fault per 2 MiB instead of
// one per 4 KiB (on a 1.1M-face mesh most of building the face adjacency), and arrays read in a
// scattered order (the edge collapser's checks) miss the TLB far less.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <utility>
#include <vector>

namespace graspd {

inline constexpr size_t kHugePageBytes = size_t{2} << 20;

// Value-initialises on resize, like std::allocator.
template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  explicit HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePageBytes) return static_cast<T*>(::operator new(bytes));
    const size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* p = std::aligned_alloc(kHugePageBytes, rounded);
    if (p == nullptr) throw std::bad_alloc();
    madvise(p, rounded, MADV_HUGEPAGE);  // a hint: its failure changes nothing but speed
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHugePageBytes) {
      ::operator delete(p);
    } else {
      std::free(p);
    }
  }
  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

// The same, but resize leaves new elements of a trivial type unwritten (for arrays that are
// then written through a pointer), so the pages are touched once, by the writes.
template <typename T>
struct HugePageUnzeroedAllocator : HugePageAllocator<T> {
  HugePageUnzeroedAllocator() = default;
  template <typename U>
  explicit HugePageUnzeroedAllocator(const HugePageUnzeroedAllocator<U>&) {}
  template <typename U>
  struct rebind {
    using other = HugePageUnzeroedAllocator<U>;
  };
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <typename U>
  bool operator==(const HugePageUnzeroedAllocator<U>&) const {
    return true;
  }
};

// New elements unwritten (see HugePageUnzeroedAllocator).
template <typename T>
using HugePageVector = std::vector<T, HugePageUnzeroedAllocator<T>>;

// New elements value-initialised (zeroed for numbers).
template <typename T>
using HugePageZeroedVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace graspd
