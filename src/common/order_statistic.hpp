#pragma once
// The k-th smallest |x| of an array of floats, exactly as std::nth_element over their absolute
// values would give it, without copying all of them: the adaptive bake's 90th percentile of each
// level's tilts (SPEC §8.3's exposure; src/bake/adaptive.cpp).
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
// mantissa), then nth_element over the values of the bucket that holds rank k, the only ones
// copied (into scratch, which it overwrites). At 10M faces nth_element over a copy of a level's
// 5M |tilt| took 40-50 ms on one thread, eight times, and the copy was 20 MB at the bake's peak.
// The histogram is 16 KB: with the top 16 bits it was 512 KB a thread and the total's 512 KB
// more, and its first pages cost a 161k-face bake 3-6 ms (these machines fault a page in some
// 15 us). Fewer values are copied whole: the mesh fuzzer's small bakes ran a quarter slower with
// the histogram.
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
  std::vector<uint64_t> count(kBuckets, 0);
#pragma omp parallel
  {
    std::vector<uint64_t> own(kBuckets, 0);
#pragma omp for schedule(static) nowait
    for (int64_t i = 0; i < int64_t(n); ++i) ++own[bucketOf(xs[size_t(i)])];
#pragma omp critical
    for (size_t b = 0; b < kBuckets; ++b) count[b] += own[b];
  }
  size_t bucket = 0, below = 0;
  while (below + count[bucket] <= k) below += count[bucket++];
  scratch.clear();
  for (size_t i = 0; i < n; ++i)
    if (bucketOf(xs[i]) == bucket) scratch.push_back(std::abs(xs[i]));
  const size_t rank = k - below;
  std::nth_element(scratch.begin(), scratch.begin() + std::ptrdiff_t(rank), scratch.end());
  return scratch[rank];
}

}  // namespace aer
