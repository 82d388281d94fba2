// The pose history: SLERP with known answers, refusal to bridge gaps or invalid samples,
// rejected timestamps, and a writer racing readers whose every answer must match the analytic
// motion (slerp of a constant-rate rotation is exact, so a torn read would show).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "core/rt/pose_history.h"

namespace vista::rt {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int64_t kMs = 1'000'000;

PoseSample sample(int64_t t_ns, double angle_z, glm::dvec3 p, bool valid = true) {
  return {t_ns, {p, glm::angleAxis(angle_z, glm::dvec3(0, 0, 1))}, valid};
}

TEST(PoseHistory, SlerpMidpointHasTheKnownAnswer) {
  PoseHistory h(16);
  ASSERT_TRUE(h.push(sample(0, 0, {0, 0, 0})));
  ASSERT_TRUE(h.push(sample(10 * kMs, kPi / 2, {10, -20, 30})));
  Pose p;
  ASSERT_EQ(h.at(5 * kMs, &p), PoseLookup::ok);
  EXPECT_LT(angle_between(p.orientation, glm::angleAxis(kPi / 4, glm::dvec3(0, 0, 1))), 1e-12);
  EXPECT_NEAR(glm::length(p.position - glm::dvec3(5, -10, 15)), 0, 1e-12);
  ASSERT_EQ(h.at(2 * kMs, &p), PoseLookup::ok);
  EXPECT_LT(angle_between(p.orientation, glm::angleAxis(kPi / 10, glm::dvec3(0, 0, 1))), 1e-12);
  ASSERT_EQ(h.at(10 * kMs, &p), PoseLookup::ok);  // exactly the newest
  EXPECT_NEAR(p.position.x, 10, 1e-12);
}

TEST(PoseHistory, TakesTheShorterArcAndHandlesNearlyEqualQuaternions) {
  PoseHistory h(16);
  PoseSample a = sample(0, 0.1, {0, 0, 0});
  PoseSample b = sample(kMs, 0.3, {0, 0, 0});
  b.pose.orientation = -b.pose.orientation;  // same rotation, other hemisphere
  h.push(a);
  h.push(b);
  Pose p;
  ASSERT_EQ(h.at(kMs / 2, &p), PoseLookup::ok);
  EXPECT_LT(angle_between(p.orientation, glm::angleAxis(0.2, glm::dvec3(0, 0, 1))), 1e-12);
  // 1e-9 rad apart: the nlerp branch, still unit length and in between.
  PoseHistory close(16);
  close.push(sample(0, 1.0, {0, 0, 0}));
  close.push(sample(kMs, 1.0 + 1e-9, {0, 0, 0}));
  ASSERT_EQ(close.at(kMs / 2, &p), PoseLookup::ok);
  EXPECT_NEAR(glm::length(p.orientation), 1.0, 1e-15);
  EXPECT_LT(angle_between(p.orientation, glm::angleAxis(1.0 + 0.5e-9, glm::dvec3(0, 0, 1))), 1e-12);
}

TEST(PoseHistory, NeverBridgesGapsOrInvalidSamples) {
  PoseHistory h(16, {.max_gap_ns = 50 * kMs, .max_extrapolation_ns = 0});
  h.push(sample(0, 0, {0, 0, 0}));
  h.push(sample(10 * kMs, 0, {1, 0, 0}));
  h.push(sample(20 * kMs, 0, {2, 0, 0}, false));  // tracker lost the sensor
  h.push(sample(30 * kMs, 0, {3, 0, 0}));
  h.push(sample(200 * kMs, 0, {4, 0, 0}));  // after a 170 ms gap
  Pose p;
  EXPECT_EQ(h.at(5 * kMs, &p), PoseLookup::ok);
  EXPECT_EQ(h.at(10 * kMs, &p),
            PoseLookup::ok);  // exactly on a valid sample next to the invalid one
  EXPECT_EQ(h.at(15 * kMs, &p), PoseLookup::invalid);
  EXPECT_EQ(h.at(25 * kMs, &p), PoseLookup::invalid);
  EXPECT_EQ(h.at(100 * kMs, &p), PoseLookup::gap);
  EXPECT_EQ(h.at(-1, &p), PoseLookup::before_start);
  EXPECT_EQ(h.at(201 * kMs, &p), PoseLookup::after_end);
  PoseHistory empty(4);
  EXPECT_EQ(empty.at(0, &p), PoseLookup::empty);
}

TEST(PoseHistory, RejectsBackwardsDuplicateAndNonFiniteSamples) {
  PoseHistory h(8);
  EXPECT_TRUE(h.push(sample(100, 0, {0, 0, 0})));
  EXPECT_FALSE(h.push(sample(100, 0, {1, 0, 0})));  // duplicate timestamp
  EXPECT_FALSE(h.push(sample(50, 0, {1, 0, 0})));   // backwards
  EXPECT_FALSE(h.push(sample(200, 0, {std::nan(""), 0, 0})));
  PoseSample q = sample(300, 0, {0, 0, 0});
  q.pose.orientation.x = INFINITY;
  EXPECT_FALSE(h.push(q));
  EXPECT_EQ(h.rejected(), 4u);
  EXPECT_EQ(h.size(), 1u);
  EXPECT_TRUE(h.push(sample(400, 0, {1, 0, 0})));
}

TEST(PoseHistory, PredictsWithinTheExtrapolationLimit) {
  PoseHistory h(8, {.max_gap_ns = 100 * kMs, .max_extrapolation_ns = 20 * kMs});
  h.push(sample(0, 0.0, {0, 0, 0}));
  h.push(sample(10 * kMs, 0.1, {1, 0, 0}));
  Pose p;
  ASSERT_EQ(h.at(15 * kMs, &p), PoseLookup::ok);
  EXPECT_NEAR(p.position.x, 1.5, 1e-12);
  EXPECT_LT(angle_between(p.orientation, glm::angleAxis(0.15, glm::dvec3(0, 0, 1))), 1e-12);
  EXPECT_EQ(h.at(31 * kMs, &p), PoseLookup::after_end);
}

TEST(PoseHistory, OldSamplesAgeOutOfTheRing) {
  PoseHistory h(4);
  for (int k = 0; k < 10; ++k) h.push(sample(k * kMs, 0, {double(k), 0, 0}));
  Pose p;
  EXPECT_EQ(h.at(2 * kMs, &p), PoseLookup::before_start);
  ASSERT_EQ(h.at(8 * kMs + kMs / 2, &p), PoseLookup::ok);
  EXPECT_NEAR(p.position.x, 8.5, 1e-12);
}

TEST(PoseHistory, ConcurrentReadersAlwaysSeeTheTrueMotion) {
  PoseHistory h(256, {.max_gap_ns = 10 * kMs, .max_extrapolation_ns = 0});
  constexpr double kRate = 2.0;  // rad/s about z
  constexpr int kSamples = 200000;
  constexpr int64_t kStep = kMs;  // 1 kHz
  auto truth = [&](int64_t t) {
    return sample(t, kRate * double(t) * 1e-9, {double(t) * 1e-6, 0, 0});
  };
  std::atomic<bool> done{false};
  std::atomic<int64_t> failures{0}, answers{0};
  auto reader = [&](unsigned seed) {
    std::mt19937 rng(seed);
    while (!done.load(std::memory_order_relaxed)) {
      PoseSample newest;
      if (!h.latest(&newest)) continue;
      const int64_t t = newest.t_ns - int64_t(rng() % uint32_t(100 * kStep));
      Pose p;
      if (h.at(t, &p) != PoseLookup::ok) continue;
      answers.fetch_add(1, std::memory_order_relaxed);
      // Angles grow without bound; compare the rotation, not the angle.
      const PoseSample want = truth(t);
      if (angle_between(p.orientation, want.pose.orientation) > 1e-9 ||
          std::abs(p.position.x - want.pose.position.x) > 1e-6) {
        failures.fetch_add(1, std::memory_order_relaxed);
      }
    }
  };
  std::thread r1(reader, 1u), r2(reader, 2u);
  for (int k = 1; k <= kSamples; ++k) h.push(truth(k * kStep));
  done = true;
  r1.join();
  r2.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GT(answers.load(), 0);
  EXPECT_EQ(h.rejected(), 0u);
}

}  // namespace
}  // namespace vista::rt
