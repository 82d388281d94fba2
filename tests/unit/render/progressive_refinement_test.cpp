// The refinement schedule: coarse while changing, halving to full resolution when still, a
// rocking cine loop of full-resolution frames, and a restart on any change.
#include "render/progressive_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"

namespace vista {
namespace {

using Action = ProgressiveStep::Action;

Camera view() {
  return perspective_camera({0, -500, 0}, {0, 0, 0}, {0, 0, 1}, 30, 64, 48);
}

TEST(ProgressiveRefinement, CoarseWhileMovingThenRefinesThenRocks) {
  ProgressiveSettings s;
  s.frame.sampling.start_spacing = 16;
  s.moving_spacing = 4;
  s.cine_frames = 7;
  ProgressiveRefinement p(s, {0, 0, 0});
  for (int i = 0; i < 3; ++i) {
    const ProgressiveStep st = p.next(view(), true);
    EXPECT_EQ(st.action, Action::render);
    EXPECT_EQ(st.settings.sampling.start_spacing, 16);
    EXPECT_EQ(st.settings.sampling.final_spacing, 4);
  }
  // Still: 2, then 1, which is cine frame 0; both continue the frame before.
  ProgressiveStep st = p.next(view(), false);
  EXPECT_EQ(st.action, Action::render);
  EXPECT_EQ(st.settings.sampling.final_spacing, 2);
  EXPECT_TRUE(st.refines_previous);
  st = p.next(view(), false);
  EXPECT_TRUE(st.refines_previous);
  EXPECT_EQ(st.action, Action::render_cine);
  EXPECT_EQ(st.cine_frame, 0);
  EXPECT_EQ(st.settings.sampling.final_spacing, 1);
  // Six more full-resolution frames at the rocking angles.
  for (int k = 1; k < 7; ++k) {
    st = p.next(view(), false);
    EXPECT_EQ(st.action, Action::render_cine);
    EXPECT_FALSE(st.refines_previous);  // a new view
    EXPECT_EQ(st.cine_frame, k);
    EXPECT_EQ(st.settings.sampling.final_spacing, 1);
    const double angle =
        std::acos(std::clamp(glm::dot(st.camera.forward, view().forward), -1.0, 1.0));
    EXPECT_NEAR(angle, std::abs(p.cine_angle(k)), 1e-9);
    EXPECT_NEAR(glm::length(st.camera.eye), 500.0, 1e-9);  // rocks about the pivot
  }
  EXPECT_NEAR(p.cine_angle(0), 0.0, 1e-15);
  // Then the kept frames play in a loop, nothing rendered.
  for (int i = 0; i < 15; ++i) {
    st = p.next(view(), false);
    EXPECT_EQ(st.action, Action::play_cine);
    EXPECT_EQ(st.cine_frame, i % 7);
  }
  // Any change restarts at coarse.
  st = p.next(view(), true);
  EXPECT_EQ(st.action, Action::render);
  EXPECT_FALSE(st.refines_previous);
  EXPECT_EQ(st.settings.sampling.final_spacing, 4);
}

TEST(ProgressiveRefinement, RockingIsASmallOscillation) {
  ProgressiveSettings s;
  s.cine_amplitude_deg = 3.0;
  ProgressiveRefinement p(s, {0, 0, 0});
  double lo = 0, hi = 0, sum = 0;
  for (int k = 0; k < 7; ++k) {
    lo = std::min(lo, p.cine_angle(k));
    hi = std::max(hi, p.cine_angle(k));
    sum += p.cine_angle(k);
  }
  EXPECT_NEAR(sum, 0.0, 1e-12);  // swings as far left as right
  EXPECT_GT(hi, 0.9 * 3.0 * M_PI / 180.0);
  EXPECT_LE(hi, 3.0 * M_PI / 180.0);
  EXPECT_NEAR(lo, -hi, 1e-12);
}

TEST(ProgressiveRefinement, WithoutCineHoldsTheRefinedFrame) {
  ProgressiveSettings s;
  s.moving_spacing = 1;
  s.cine_frames = 0;
  ProgressiveRefinement p(s, {0, 0, 0});
  EXPECT_EQ(p.next(view(), true).settings.sampling.final_spacing, 1);
  const ProgressiveStep st = p.next(view(), false);  // renders full resolution once more
  EXPECT_EQ(st.action, Action::render);
  EXPECT_EQ(st.settings.sampling.final_spacing, 1);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(p.next(view(), false).action, Action::hold);
}

TEST(ProgressiveRefinement, TargetFrameTimeChoosesTheMovingLevel) {
  ProgressiveSettings s;
  s.frame.sampling.start_spacing = 16;
  s.moving_spacing = 4;
  s.target_frame_s = 0.010;
  ProgressiveRefinement p(s, {0, 0, 0});
  std::vector<int> levels;
  for (int i = 0; i < 4; ++i) {
    levels.push_back(p.next(view(), true).settings.sampling.final_spacing);
    p.frame_took(0.030);  // too slow: coarser, up to the start spacing
  }
  EXPECT_EQ(levels, (std::vector<int>{4, 8, 16, 16}));
  levels.clear();
  for (int i = 0; i < 6; ++i) {
    levels.push_back(p.next(view(), true).settings.sampling.final_spacing);
    p.frame_took(0.001);  // fast: finer, down to every pixel
  }
  EXPECT_EQ(levels, (std::vector<int>{16, 8, 4, 2, 1, 1}));
  // Refinement frames do not move the moving level.
  p.next(view(), false);
  p.frame_took(1.0);
  EXPECT_EQ(p.moving_spacing(), 1);
}

TEST(ProgressiveRefinement, RejectsBadSettings) {
  ProgressiveSettings s;
  s.moving_spacing = 32;  // coarser than the start
  EXPECT_THROW(ProgressiveRefinement(s, {}), InputError);
  s.moving_spacing = 4;
  s.cine_frames = -1;
  EXPECT_THROW(ProgressiveRefinement(s, {}), InputError);
}

}  // namespace
}  // namespace vista
