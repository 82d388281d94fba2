// A whole session replayed with allocation and mutex traps armed on its render and control
// threads once start-up is over: head-tracked stereo, a scripted joystick steering a beam, the
// dose engine recomputing, a cut plane and beam outlines redrawn. They must take none.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>

#include "core/monotonic_clock.h"
#include "mocks/simulated_devices.h"
#include "tests/support/allocation_trap.h"
#include "tests/support/session_fixture.h"

namespace vista {
namespace {

TEST(SessionRealtime, RenderAndControlThreadsNeitherAllocateNorLock) {
  auto scene = test::load_session_scene();
  auto engine = test::start_engine(*scene);
  SessionOptions o = test::small_session(*engine, 192, 96);
  o.view.view = SessionDescription::View::screen;
  o.view.stereo = SessionDescription::Stereo::side_by_side;
  o.view.screen_lower_left = {-260, -130, 0};
  o.view.screen_lower_right = {260, -130, 0};
  o.view.screen_upper_left = {-260, 130, 0};
  o.stop_when_inputs_end = true;
  o.settle_s = 0.3;
  test::ThreadTrapRecord render, control;
  o.realtime_hook = [&](const char* thread, bool steady) {
    (std::string_view(thread) == "render" ? render : control).hook(steady);
  };

  uint64_t frames_with_dose_edits = 0;
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
    if (f.dose_edits > 0) ++frames_with_dose_edits;
  };
  SessionDevices d;
  auto script = std::make_shared<mocks::JoystickScript>(
      mocks::parse_joystick_script(test::kTurnGantryScript, "turn"));
  const int64_t start = monotonic_ns();
  d.joystick = [script, start]() -> std::unique_ptr<hid::HidTransport> {
    return std::make_unique<mocks::ScriptedJoystick>(*script, mocks::Pacing::recorded, start);
  };
  d.head_tracker = [start]() -> std::unique_ptr<hid::HidTransport> {
    return std::make_unique<mocks::SimulatedHeadTracker>(mocks::HeadMotion{},
                                                         mocks::Pacing::recorded, start, 3.0);
  };
  InteractiveSession session(scene->scene, o, d);
  const SessionSummary sum = session.run();
  ASSERT_TRUE(render.armed && render.disarmed);
  ASSERT_TRUE(control.armed && control.disarmed);
  EXPECT_GT(sum.frames, 20u);
  EXPECT_GT(sum.edits_sent, 3u) << "the joystick did not steer";
  EXPECT_GT(frames_with_dose_edits, 0u) << "no steered dose was ever shown";
  EXPECT_GT(sum.head_to_photon_ms.count, 0u) << "the head tracker was not used";
  EXPECT_EQ(render.allocations, 0);
  EXPECT_EQ(render.locks, 0);
  EXPECT_EQ(control.allocations, 0);
  EXPECT_EQ(control.locks, 0);
}

// Still, the render thread refines and then completes the picture band by band: that too
// after start-up without allocating or locking.
TEST(SessionRealtime, CompletingAStillPictureNeitherAllocatesNorLocks) {
  auto scene = test::load_session_scene();
  auto engine = test::start_engine(*scene);
  SessionOptions o = test::small_session(*engine, 192, 96);
  o.dose_engine.reset();  // nothing arrives: the picture stays still
  o.complete_rows = 8;    // 97 lattice rows: 13 bands, most after the steady state is declared
  o.seconds = 1.5;
  test::ThreadTrapRecord render;
  o.realtime_hook = [&](const char* thread, bool steady) {
    if (std::string_view(thread) == "render") render.hook(steady);
  };
  int completed = 0, bands = 0;
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
    completed += f.every_pixel && !f.repeated;
    bands += !f.repeated && f.index >= 3;
  };
  InteractiveSession session(scene->scene, o, SessionDevices{});
  session.run();
  ASSERT_TRUE(render.armed && render.disarmed);
  EXPECT_EQ(completed, 1);
  EXPECT_GE(bands, 10);  // bands cast while armed
  EXPECT_EQ(render.allocations, 0);
  EXPECT_EQ(render.locks, 0);
}

}  // namespace
}  // namespace vista
