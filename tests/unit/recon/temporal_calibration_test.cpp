// Temporal calibration on a synthetic recording with a known lag: a probe moved up and down
// irregularly over a water-bath floor, imaged at 40 frames/s with speckle, tracked at 100 Hz
// on a clock that runs a known amount off the video's.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "firmware-host/recon/sequence_reconstruction.h"
#include "recon/temporal_calibration.h"

namespace vista::recon {
namespace {

constexpr int kW = 128, kH = 96;
constexpr double kPixelMm = 0.5, kFloorMm = 30.0;

double height_mm(double t) {
  return 10.0 * std::sin(2 * M_PI * 0.4 * t) + 4.0 * std::sin(2 * M_PI * 1.1 * t + 1.0);
}

struct Recording {
  std::vector<TimedValue> video, tracker;
};

Recording record(double lag_s, double seconds = 6.0) {
  Recording r;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> speckle(0, 40);
  std::normal_distribution<double> jitter(0.0, 0.05);
  const FrameMask mask(kW, kH);
  std::vector<uint8_t> px(size_t(kW) * kH);
  for (double t = 0; t < seconds; t += 1.0 / 40.0) {
    const double row = (kFloorMm - height_mm(t)) / kPixelMm;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const double d = std::abs(y - row);
        px[size_t(y * kW + x)] = uint8_t(std::min(255.0, speckle(rng) + (d < 1.5 ? 200.0 : 0.0)));
      }
    const auto depth = reflector_depth(px.data(), kW, mask);
    if (depth) r.video.push_back({t, *depth});
  }
  std::vector<TimedPose> poses;
  for (double tt = 0; tt < seconds; tt += 0.01) {
    TimedPose p;
    p.t_ns = int64_t(std::llround(tt * 1e9));
    // The tracker's clock reads lag_s more than the video's at the same instant.
    p.pose.position = glm::dvec3(100.0, -50.0, 200.0 + height_mm(tt - lag_s) + jitter(rng));
    poses.push_back(p);
  }
  r.tracker = principal_motion(poses);
  return r;
}

TEST(TemporalCalibration, ReflectorDepthFollowsTheFloor) {
  const FrameMask mask(kW, kH);
  std::vector<uint8_t> px(size_t(kW) * kH, 20);
  for (int x = 0; x < kW; ++x) px[size_t(61 * kW + x)] = px[size_t(62 * kW + x)] = 220;
  const auto d = reflector_depth(px.data(), kW, mask);
  ASSERT_TRUE(d);
  EXPECT_NEAR(*d, 61.5, 1.0);
  std::vector<uint8_t> flat(size_t(kW) * kH, 30);
  EXPECT_FALSE(reflector_depth(flat.data(), kW, mask));  // nothing stands out
}

TEST(TemporalCalibration, FindsAKnownLagEitherWay) {
  for (double lag : {0.037, -0.023, 0.0}) {
    const Recording r = record(lag);
    ASSERT_GT(r.video.size(), 200u);
    const LagEstimate e = estimate_lag(r.video, r.tracker);
    ASSERT_TRUE(e.ok) << e.why;
    std::printf("  true lag %+.1f ms: estimated %+.2f ms, correlation %.4f\n", lag * 1e3,
                e.lag_s * 1e3, e.correlation);
    EXPECT_NEAR(e.lag_s, lag, 0.001);
    EXPECT_GT(e.correlation, 0.99);
  }
}

TEST(TemporalCalibration, AStillProbeOrAShortRecordingIsRefused) {
  Recording r = record(0.0);
  for (TimedValue& v : r.tracker) v.value = 1.0;  // nothing moved
  EXPECT_FALSE(estimate_lag(r.video, r.tracker).ok);
  const std::vector<TimedValue> few(r.video.begin(), r.video.begin() + 4);
  const LagEstimate e = estimate_lag(few, r.tracker);
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.why.find("too few"), std::string::npos);
}

// The same motion as a PLUS recording would hold it: each frame with the transform the tracker
// gave at the frame's timestamp on its own clock, which is the pose lag_s earlier.
TEST(TemporalCalibration, FromARecordedSweepOfAFlatTarget) {
  const double lag = 0.031;
  PlusSequence s;
  s.width = kW;
  s.height = kH;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> speckle(0, 40);
  for (int k = 0; k < 240; ++k) {
    const double t = k / 40.0;
    PlusFrame f;
    f.timestamp_s = 500.0 + t;
    glm::dmat4 m(1.0);
    m[3] = glm::dvec4(100.0, -50.0, 200.0 + height_mm(t - lag), 1.0);
    f.transforms["ProbeToTracker"] = {m, true};
    s.frames.push_back(f);
    const double row = (kFloorMm - height_mm(t)) / kPixelMm;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        s.pixels.push_back(
            uint8_t(std::min(255.0, speckle(rng) + (std::abs(y - row) < 1.5 ? 200.0 : 0.0))));
  }
  const LagEstimate e = estimate_sequence_lag(s, PlusVolumeReconstruction{});
  ASSERT_TRUE(e.ok) << e.why;
  EXPECT_NEAR(e.lag_s, lag, 0.002);
  // A sweep over anatomy is no flat target: refused, not a made-up lag.
  PlusSequence scrambled = s;
  std::shuffle(scrambled.pixels.begin(), scrambled.pixels.end(), rng);
  EXPECT_FALSE(estimate_sequence_lag(scrambled, PlusVolumeReconstruction{}).ok);
}

}  // namespace
}  // namespace vista::recon
