#pragma once
// A stable counting sort of entries into buckets, on every thread: each thread takes a run of the
// items, and a bucket holds thread 0's entries, then thread 1's, ..., each in item order, so the
// layout is one thread's whatever the thread count (the patch graph's border pairs by patch, a
// field's vertices by group).
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace aer {

// emit(i, put) calls put(bucket, value) for each entry of item i, i in [0, count), bucket <
// buckets; it is called twice an item (counting, then placing), and must emit the same entries
// both times. On return offsets (buckets + 1) delimit each bucket's values, in item order; on
// every thread where `parallel`. Extra memory: threads x buckets counters.
template <typename Emit>
void stableBucketSort(uint32_t count, uint32_t buckets, bool parallel, const Emit& emit,
                      std::vector<uint32_t>& offsets, std::vector<uint32_t>& values) {
  const uint32_t threads = parallel ? static_cast<uint32_t>(std::max(omp_get_max_threads(), 1)) : 1;
  std::vector<uint32_t> cursor(size_t{threads} * buckets, 0);  // [t * buckets + b]
  const auto pass = [&](const auto& put) {
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (parallel)
    for (int64_t ti = 0; ti < int64_t(threads); ++ti) {
      uint32_t* row = cursor.data() + size_t(ti) * buckets;
      const auto t = static_cast<uint64_t>(ti);
      const auto begin = uint32_t(count * t / threads), end = uint32_t(count * (t + 1) / threads);
      for (uint32_t i = begin; i < end; ++i)
        emit(i, [&](uint32_t bucket, uint32_t value) { put(row, bucket, value); });
    }
  };
  pass([](uint32_t* counts, uint32_t bucket, uint32_t) { ++counts[bucket]; });
  offsets.assign(size_t{buckets} + 1, 0);
  uint32_t at = 0;
  for (uint32_t b = 0; b < buckets; ++b) {
    offsets[b] = at;
    for (uint32_t t = 0; t < threads; ++t) {
      const uint32_t n = cursor[size_t{t} * buckets + b];
      cursor[size_t{t} * buckets + b] = at;  // the first slot of thread t's entries in bucket b
      at += n;
    }
  }
  offsets[buckets] = at;
  values.resize(at);
  pass([&](uint32_t* next, uint32_t bucket, uint32_t value) { values[next[bucket]++] = value; });
}

}  // namespace aer
