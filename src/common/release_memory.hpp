#pragma once
// Handing freed heap pages back to the system between the bake's stages.
#include <cstddef>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace aer {

// Arrays under malloc's mmap threshold (32 MB at most, glibc raises it as large blocks are freed)
// come from the heap, and freeing them leaves their pages resident: a later array above the
// threshold is mapped beside them, and the peak is what the process once held, not what it holds
// (a 10M-face bake: the hierarchy's scratch, about 60 MB; the finest field's gather, 50 MB). Pages
// handed back are faulted in (and zeroed) again by the stages after, which at 161k faces cost a
// tenth of the bake (page faults 3,261 -> 1,865 without the trim, the peak the same): so only
// where the freed memory is large.
inline constexpr size_t kTrimFreedBytes = size_t{64} << 20;
inline void releaseFreedMemory() {
#if defined(__GLIBC__)
  if (mallinfo2().fordblks >= kTrimFreedBytes) malloc_trim(0);
#endif
}

}  // namespace aer
