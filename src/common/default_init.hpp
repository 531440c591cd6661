#pragma once
// std::vector<T, DefaultInitAllocator<T>>: a vector whose vector(n) and resize(n) leave new
// elements of a trivial type default-initialised (unwritten) instead of zeroed, for arrays that a
// loop on every thread then fills whole. Zeroed first, such an array is written twice, and the
// first time on one thread: at 10M faces each normal field is 30 MB and each level's tilts 20 MB,
// and their page faults (the kernel's clearing of each fresh page) come with the zeros. Left
// unwritten, the pages are first touched, and cleared, by the threads that fill them. The filler
// must write every element before any is read.
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace aer {

template <typename T>
class DefaultInitAllocator : public std::allocator<T> {
 public:
  template <typename U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() noexcept = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}  // NOLINT: as std::allocator

  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// A vector that a parallel loop fills whole: see DefaultInitAllocator.
template <typename T>
using FilledVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace aer
