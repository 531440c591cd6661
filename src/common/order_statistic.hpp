#pragma once
// The k-th smallest |x| of an array of floats, exactly as std::nth_element over their absolute
// values would give it, without copying all of them: the adaptive bake's 90th percentile of each
// level's tilts (SPEC §8.3's exposure; src/bake/adaptive.cpp).
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace aer {

// The k-th smallest (0-based) of |xs[0]|, ..., |xs[n - 1]| (k < n; std::logic_error otherwise).
// Above 65536 values in two passes on every thread: a histogram of the values' top 12 bits (for
// non-negative floats the bits order as the values do: the exponent and three bits of the
// mantissa), then the values of the bucket that holds rank k, the only ones copied (into
// scratch, which it overwrites), and nth_element over them. At 10M faces nth_element over a copy
// of a level's 5M |tilt| took 40-50 ms on one thread, eight times, and the copy was 20 MB at the
// bake's peak; the copying pass on one thread was then a fifth of each level's shading on two.
// The histogram is 16 KB a thread: with the top 16 bits it was 512 KB a thread and the total's
// 512 KB more, and its first pages cost a 161k-face bake 3-6 ms (these machines fault a page in
// some 15 us). Fewer values are copied whole: the mesh fuzzer's small bakes ran a quarter slower
// with the histogram.
inline float orderStatisticOfAbs(std::span<const float> xs, size_t k, std::vector<float>& scratch) {
  constexpr size_t kBucketShift = 20, kBuckets = size_t{1} << (32 - kBucketShift);
  constexpr size_t kHistogramValues = 65536;
  const size_t n = xs.size();
  if (k >= n) throw std::logic_error("orderStatisticOfAbs: rank beyond the values");
  if (n <= kHistogramValues) {
    scratch.resize(n);
    for (size_t i = 0; i < n; ++i) scratch[i] = std::abs(xs[i]);
    std::nth_element(scratch.begin(), scratch.begin() + std::ptrdiff_t(k), scratch.end());
    return scratch[k];
  }
  const auto bucketOf = [](float x) {
    return std::bit_cast<uint32_t>(std::abs(x)) >> kBucketShift;
  };
  // Each thread counts its part of the values, then copies those of the bucket that holds rank
  // k to its place among them (the k-th value does not depend on their order).
  std::vector<std::vector<uint64_t>> counts;
  size_t bucket = 0, below = 0;
#pragma omp parallel
  {
    const size_t parts = size_t(omp_get_num_threads()), t = size_t(omp_get_thread_num());
    const size_t begin = n * t / parts, end = n * (t + 1) / parts;
#pragma omp single
    counts.resize(parts);
    std::vector<uint64_t>& own = counts[t];
    own.assign(kBuckets, 0);
    for (size_t i = begin; i < end; ++i) ++own[bucketOf(xs[i])];
#pragma omp barrier
#pragma omp single
    {
      const auto inBucket = [&](size_t b) {
        uint64_t c = 0;
        for (const std::vector<uint64_t>& part : counts) c += part[b];
        return c;
      };
      for (uint64_t c = inBucket(0); below + c <= k; c = inBucket(++bucket)) below += c;
      scratch.resize(inBucket(bucket));
    }
    size_t at = 0;
    for (size_t p = 0; p < t; ++p) at += counts[p][bucket];
    const uint32_t wanted = uint32_t(bucket);
    float* out = scratch.data() + at;
    for (size_t i = begin; i < end; ++i)
      if (bucketOf(xs[i]) == wanted) *out++ = std::abs(xs[i]);
  }
  const size_t rank = k - below;
  std::nth_element(scratch.begin(), scratch.begin() + std::ptrdiff_t(rank), scratch.end());
  return scratch[rank];
}

}  // namespace aer
