// An allocator whose resize() leaves new elements uninitialised, for large
// arrays that a parallel pass fills completely anyway: no serial memset
// first, and each page is first touched by the thread that fills it.
#pragma once
#include <memory>
#include <vector>

namespace immerse {

template <class T>
struct DefaultInit : std::allocator<T> {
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
