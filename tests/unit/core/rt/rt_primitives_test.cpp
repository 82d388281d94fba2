// The lock-free handoffs: a triple buffer never shows a torn or older value, an SPSC ring keeps
// order and counts what a full ring refused. Run under ThreadSanitizer in CI's sanitizer build.
#include <gtest/gtest.h>

#include <thread>

#include "core/rt/spsc_ring.h"
#include "core/rt/triple_buffer.h"

namespace vista::rt {
namespace {

struct Payload {
  uint64_t sequence = 0;
  uint64_t words[15] = {};  // all equal to sequence: a torn read shows as a mismatch
};

TEST(TripleBuffer, ReaderSeesWholeValuesInOrder) {
  TripleBuffer<Payload> tb;
  constexpr uint64_t kCount = 200000;
  std::thread writer([&] {
    for (uint64_t s = 1; s <= kCount; ++s) {
      Payload& p = tb.back();
      p.sequence = s;
      for (auto& w : p.words) w = s;
      tb.publish();
    }
  });
  uint64_t last = 0, taken = 0;
  while (last < kCount) {
    if (!tb.acquire()) continue;
    const Payload& p = tb.front();
    ASSERT_GT(p.sequence, last);  // never older than what was already taken
    for (uint64_t w : p.words) ASSERT_EQ(w, p.sequence);
    last = p.sequence;
    ++taken;
  }
  writer.join();
  EXPECT_GT(taken, 0u);
  EXPECT_FALSE(tb.acquire());  // nothing newer than the last value
}

TEST(TripleBuffer, NothingPublishedNothingAcquired) {
  TripleBuffer<int> tb;
  EXPECT_FALSE(tb.acquire());
  tb.back() = 7;
  tb.publish();
  ASSERT_TRUE(tb.acquire());
  EXPECT_EQ(tb.front(), 7);
  tb.back() = 8;
  tb.publish();
  tb.back() = 9;
  tb.publish();  // 8 is overwritten before the reader looks: latest value wins
  ASSERT_TRUE(tb.acquire());
  EXPECT_EQ(tb.front(), 9);
}

TEST(SpscRing, KeepsOrderAcrossThreads) {
  SpscRing<uint64_t, 256> ring;
  constexpr uint64_t kCount = 500000;
  std::thread producer([&] {
    for (uint64_t v = 0; v < kCount;)
      if (ring.push(v)) ++v;
  });
  uint64_t expect = 0, v = 0;
  while (expect < kCount) {
    if (ring.pop(&v)) {
      ASSERT_EQ(v, expect++);
    }
  }
  producer.join();
  EXPECT_EQ(ring.size(), 0u);
}

TEST(SpscRing, AFullRingRefusesAndCounts) {
  SpscRing<int, 4> ring;
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(ring.push(k));
  EXPECT_FALSE(ring.push(99));
  EXPECT_EQ(ring.dropped(), 1u);
  int v = -1;
  ASSERT_TRUE(ring.pop(&v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(ring.push(4));
  for (int k = 1; k <= 4; ++k) {
    ASSERT_TRUE(ring.pop(&v));
    EXPECT_EQ(v, k);
  }
  EXPECT_FALSE(ring.pop(&v));
}

}  // namespace
}  // namespace vista::rt
