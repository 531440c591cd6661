#pragma once
// Work over items 0..count-1 whose output is appended item by item (CSR rows, samples): blocks of
// items made on every thread, joined in item order on the calling thread, so that the output is
// one thread's whatever the thread count, with only a wave of blocks held beside it rather than a
// second copy.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace aer {

// For items [0, count) in blocks of block_items: on every thread, scratch = make_scratch() once,
// then make(scratch, block, begin, end) fills a Block for items [begin, end), `wave` blocks at a
// time; join(block, begin, end) takes each wave's blocks in order, on the calling thread, while
// the other threads make the next wave (two sets of blocks, one made while the other is joined:
// joined between the waves, the copies left every other thread waiting, and at 10M faces the
// second field's cut took as long on two threads as on one). Block should be alignas(64): blocks
// made side by side on two threads would otherwise share the cache lines their growing vectors'
// ends lie in (two threads were slower than one). Blocks are reused from wave to wave (make must
// reset what it fills).
template <typename Block, typename MakeScratch, typename Make, typename Join>
void inOrderedBlocks(uint32_t count, uint32_t block_items, uint32_t wave,
                     const MakeScratch& make_scratch, const Make& make, const Join& join) {
  std::vector<Block> blocks(2 * size_t{wave});
  const uint32_t total = (count + block_items - 1) / block_items;
  const uint32_t waves = (total + wave - 1) / wave;
#pragma omp parallel
  {
    auto scratch = make_scratch();
    for (uint32_t w = 0; w <= waves; ++w) {
      // On the calling thread, so that what join grows comes from its malloc arena, not a
      // worker's (glibc gives each thread its own: output grown on a worker stayed scattered
      // there, 15-40 MB more resident at a 10M-face bake's peak). Wave w - 1 was made before
      // the barrier that ended its loop; the others go on to make wave w meanwhile.
#pragma omp master
      if (w > 0) {
        const uint32_t first = (w - 1) * wave, n = std::min(wave, total - first);
        Block* set = blocks.data() + size_t{(w - 1) % 2} * wave;
        for (uint32_t b = 0; b < n; ++b) {
          const uint32_t begin = (first + b) * block_items;
          join(set[b], begin, std::min(begin + block_items, count));
        }
      }
      if (w == waves) break;
      const uint32_t first = w * wave, n = std::min(wave, total - first);
      Block* set = blocks.data() + size_t{w % 2} * wave;
      // (This set last held wave w - 2, which the calling thread joined before it entered the
      // loop of wave w - 1, whose barrier every thread has passed.)
#pragma omp for schedule(dynamic, 1)
      for (int64_t bi = 0; bi < int64_t(n); ++bi) {
        const uint32_t begin = (first + uint32_t(bi)) * block_items;
        make(scratch, set[size_t(bi)], begin, std::min(begin + block_items, count));
      }  // (the loop's barrier: the wave is made, and the wave before it joined)
    }
  }
}

}  // namespace aer
