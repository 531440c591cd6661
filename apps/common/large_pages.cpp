// The apps' operator new: the standard one (malloc), plus a hint that arrays of 8 MB and more
// may live in transparent huge pages. A 10M-face bake touches about 2 GB of fresh arrays; in 4 KB
// pages each one is a page fault (and, in a virtual machine, an exit to the hypervisor): loading a
// 10M-face PLY spent 40% of its time there, the bake a fifth of its CPU. With THP in "madvise"
// mode (Debian's default) the kernel maps such arrays 2 MB at a time. Memory is still malloc's:
// delete is free, and nothing changes where THP is off ("never") or the hint is refused.
// Sanitizer builds keep their own allocator.
//
// The smaller arrays (a 161k-face bake's are 0.5-2 MB: its working set of 20 MB is some 5000
// faults, measured at 15 us each on these virtual machines, a fifth of the bake) come from
// malloc's heap, which only glibc itself can mark as it grows (the tunable glibc.malloc.hugetlb,
// read once at start-up): preferHugePages starts the program again with it set.
#include "large_pages.hpp"

#if !defined(__SANITIZE_ADDRESS__)
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>
#include <string>

namespace {

constexpr std::size_t kLarge = std::size_t{8} << 20;
constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;

void* allocate(std::size_t size) noexcept {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p != nullptr && size >= kLarge) {
    const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t begin = (at + kHugePage - 1) & ~(kHugePage - 1);
    const std::uintptr_t end = (at + size) & ~(kHugePage - 1);
    if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
  return p;
}

void* allocateOrThrow(std::size_t size) {
  void* p = allocate(size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

}  // namespace

void* operator new(std::size_t size) {
  return allocateOrThrow(size);
}
void* operator new[](std::size_t size) {
  return allocateOrThrow(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return allocate(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return allocate(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

void aer::app::preferHugePages(char** argv) {
#if defined(__GLIBC__)
  // Where the user set the tunable (or this is the second start), as it is.
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb") != nullptr) return;
  // Only "madvise" mode needs it: "always" maps the heap in huge pages anyway, "never" never.
  std::ifstream mode_file("/sys/kernel/mm/transparent_hugepage/enabled");
  const std::string mode((std::istreambuf_iterator<char>(mode_file)),
                         std::istreambuf_iterator<char>());
  if (mode.find("[madvise]") == std::string::npos) return;
  const std::string value = tunables != nullptr && *tunables != '\0'
                                ? std::string(tunables) + ":glibc.malloc.hugetlb=1"
                                : std::string("glibc.malloc.hugetlb=1");
  if (::setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // No /proc, or no permission: on as it is (the variable stays set, so no second try).
#else
  (void)argv;
#endif
}
#else
void aer::app::preferHugePages(char**) {}
#endif
