// The capture thread hands frames across without copying pixels: every frame of a recording
// arrives in order with its pixels intact; a consumer that holds everything makes it drop and
// count frames rather than stall; an unplugged camera is lost, then picked up again.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/monotonic_clock.h"
#include "firmware-host/devices/video_reader.h"
#include "mocks/fake_v4l2_device.h"
#include "tests/support/shared_sequences.h"

namespace vista::devices {
namespace {

template <typename Pred>
bool eventually(Pred p, int ms = 10000) {
  for (int k = 0; k < ms / 2; ++k) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return p();
}

TEST(VideoReader, EveryFrameArrivesInOrderWithItsPixels) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  mocks::FakeV4l2Device dev(*test::spine_phantom(), "/dev/video7", mocks::Pacing::recorded,
                            monotonic_ns());
  VideoReader reader(dev, "/dev/video7", {}, true);
  reader.start();
  size_t k = 0;
  ASSERT_TRUE(eventually([&] {
    v4l2::CapturedFrame f;
    while (reader.next(&f)) {
      const auto px = reader.pixels(f), want = test::spine_phantom()->frame_pixels(k);
      EXPECT_TRUE(std::equal(want.begin(), want.end(), px.begin())) << k;
      EXPECT_EQ(f.sequence, k);
      reader.release(f);
      ++k;
    }
    return k == test::spine_phantom()->frames.size();
  }));
  EXPECT_EQ(reader.dropped_here(), 0u);
}

TEST(VideoReader, AConsumerHoldingEveryBufferCausesDropsNotAStall) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  mocks::FakeV4l2Device dev(*test::spine_phantom(), "/dev/video7", mocks::Pacing::fastest, 0);
  dev.set_loop(true);
  VideoReader reader(dev, "/dev/video7", {0, 0, {}, 8}, true);
  reader.start();
  std::vector<v4l2::CapturedFrame> held;
  ASSERT_TRUE(eventually([&] {
    v4l2::CapturedFrame f;
    while (held.size() < 3 && reader.next(&f)) held.push_back(f);
    return held.size() == 3;
  }));
  // Three buffers held, the ring fills with the rest; the driver keeps delivering, so frames
  // are dropped here and the stream goes on.
  ASSERT_TRUE(eventually([&] { return reader.dropped_here() > 10; }));
  for (const auto& f : held) reader.release(f);
  const uint64_t before = reader.frames();
  ASSERT_TRUE(eventually([&] {
    v4l2::CapturedFrame f;
    while (reader.next(&f)) reader.release(f);
    return reader.frames() > before + 20;
  }));
}

TEST(VideoReader, UnpluggedCameraIsLostThenPickedUpAgain) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  mocks::FakeV4l2Device dev(*test::spine_phantom(), "/dev/video7", mocks::Pacing::fastest, 0);
  dev.set_loop(true);
  VideoReader reader(dev, "/dev/video7", {}, true);
  reader.start();
  auto drain = [&] {
    v4l2::CapturedFrame f;
    while (reader.next(&f)) reader.release(f);
  };
  ASSERT_TRUE(eventually([&] {
    drain();
    return reader.frames() > 5;
  }));
  dev.unplug();
  ASSERT_TRUE(eventually([&] {
    drain();
    return reader.state() == DeviceState::lost;
  }));
  EXPECT_EQ(reader.losses(), 1u);
  dev.replug();
  const uint64_t before = reader.frames();
  ASSERT_TRUE(eventually([&] {
    drain();
    return reader.state() == DeviceState::running && reader.frames() > before + 5;
  }));
}

}  // namespace
}  // namespace vista::devices
