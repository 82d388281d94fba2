// The pool's split of [0, n) into parts: slices that tile it in order and differ by at most one
// item, the part that holds an item found from the same split, and parallel_for visiting each
// item once whatever the pool's size.
#include "core/rt/worker_pool.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <vector>

namespace vista {
namespace {

TEST(WorkerPool, SlicesTileTheRangeInOrderAndHoldTheirItems) {
  for (int n : {0, 1, 2, 7, 113, 512, 4096})
    for (int parts : {1, 2, 3, 4, 7, 16}) {
      int next = 0, smallest = n, largest = 0;
      for (int p = 0; p < parts; ++p) {
        const Slice s = slice_of(n, p, parts);
        ASSERT_EQ(s.begin, next) << n << " items, part " << p << " of " << parts;
        ASSERT_LE(s.begin, s.end);
        for (int i = s.begin; i < s.end; ++i)
          ASSERT_EQ(part_holding(i, n, parts), p) << "item " << i << " of " << n;
        smallest = std::min(smallest, s.end - s.begin);
        largest = std::max(largest, s.end - s.begin);
        next = s.end;
      }
      EXPECT_EQ(next, n);
      EXPECT_LE(largest - smallest, 1) << n << " items in " << parts << " parts";
    }
}

TEST(WorkerPool, ParallelForVisitsEachItemOnce) {
  for (int threads : {1, 2, 3}) {
    WorkerPool pool(threads);
    std::vector<std::atomic<int>> seen(1000);
    parallel_for(pool, 1000, [&](int k) { seen[size_t(k)].fetch_add(1); });
    for (size_t k = 0; k < seen.size(); ++k) ASSERT_EQ(seen[k].load(), 1) << "item " << k;
  }
}

}  // namespace
}  // namespace vista
