// An allocator whose resize() leaves new elements uninitialised, for large
// arrays that a parallel pass fills completely anyway: no serial memset
// first, and each page is first touched by the thread that fills it. Arrays
// of kBigBlockBytes or more come from the pool of core/big_blocks.hpp,
// which hands a freed array's pages to the next (under AddressSanitizer,
// from the sanitizer's allocator, which checks them).
#pragma once
#include <memory>
#include <new>
#include <vector>

#include "core/big_blocks.hpp"

namespace immerse {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kUseBigBlocks = false;
#else
inline constexpr bool kUseBigBlocks = true;
#endif

// The pool for large arrays, the heap for the rest; elements initialised as
// std::allocator does.
template <class T>
struct PoolAlloc : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = PoolAlloc<U>;
  };
  PoolAlloc() = default;
  template <class U>
  PoolAlloc(const PoolAlloc<U>&) {}
  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    if (kUseBigBlocks && n * sizeof(T) >= kBigBlockBytes) return static_cast<T*>(big_allocate(n * sizeof(T)));
    return std::allocator<T>::allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (kUseBigBlocks && n * sizeof(T) >= kBigBlockBytes) big_free(p, n * sizeof(T));
    else std::allocator<T>::deallocate(p, n);
  }
};

// A vector that may be large, its elements initialised as in std::vector.
template <class T>
using Pooled = std::vector<T, PoolAlloc<T>>;

template <class T>
struct DefaultInit : PoolAlloc<T> {
  template <class U>
  struct rebind {
    using other = DefaultInit<U>;
  };
  DefaultInit() = default;
  template <class U>
  DefaultInit(const DefaultInit<U>&) {}
  template <class U>
  void construct(U* p) {
    ::new (static_cast<void*>(p)) U;  // default-, not value-initialised
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using FillLater = std::vector<T, DefaultInit<T>>;

}  // namespace immerse
