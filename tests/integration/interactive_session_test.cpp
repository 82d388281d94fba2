// The interactive session end to end on mocks: a scripted joystick turns a beam, the engine
// recomputes, and the rendered dose isosurface turns with it; the engine killed and restarted,
// a joystick unplugged and replugged, and the headless sinks.
#include "firmware-host/session/interactive_session.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "firmware-host/session/frame_sinks.h"
#include "firmware-host/session/sink_queue.h"
#include "io/png_file.h"
#include "mocks/reference_descriptors.h"
#include "mocks/simulated_devices.h"
#include "tests/support/session_fixture.h"

namespace vista {
namespace {

using test::axis_difference;
using test::green_blob;

SessionDevices scripted_joystick(const char* script) {
  SessionDevices d;
  auto parsed =
      std::make_shared<mocks::JoystickScript>(mocks::parse_joystick_script(script, "test script"));
  const int64_t start = monotonic_ns();
  d.joystick = [parsed, start]() -> std::unique_ptr<hid::HidTransport> {
    return std::make_unique<mocks::ScriptedJoystick>(*parsed, mocks::Pacing::recorded, start);
  };
  return d;
}

class InteractiveSessionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = test::load_session_scene().release(); }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static test::SessionScene* scene_;
};
test::SessionScene* InteractiveSessionTest::scene_ = nullptr;

TEST_F(InteractiveSessionTest, JoystickTurnsTheBeamAndTheRenderedDoseFollows) {
  auto engine = test::start_engine(*scene_);
  SessionOptions o = test::small_session(*engine);
  o.stop_when_inputs_end = true;
  o.settle_s = 0.5;
  RgbImage before, after;
  SessionFrame first_dose, last;
  uint64_t final_gantry_frame = 0, final_dose_frame = 0;
  double final_gantry = -1;
  o.on_frame = [&](const SessionFrame& f, const RgbImage& img) {
    if (f.dose_revision > 0 && before.rgb.empty()) {
      before = img;
      first_dose = f;
    }
    if (f.gantry_deg != final_gantry) {
      final_gantry = f.gantry_deg;
      final_gantry_frame = f.index;
      final_dose_frame = 0;
    }
    if (f.dose_edits != last.dose_edits && final_dose_frame == 0) final_dose_frame = f.index;
    last = f;
    after = img;
  };
  InteractiveSession session(scene_->scene, o, scripted_joystick(test::kTurnGantryScript));
  const SessionSummary sum = session.run();

  ASSERT_FALSE(before.rgb.empty()) << "no frame ever showed a dose";
  EXPECT_EQ(first_dose.dose_edits, 0u);
  // The script asks for about 60 degrees from 270; a starved control thread (sanitizers, a
  // busy machine) integrates less of it, but the beam must have turned well past noise.
  EXPECT_GT(last.gantry_deg, 270.0 + 25.0);
  EXPECT_LT(last.gantry_deg, 270.0 + 70.0);
  EXPECT_GT(sum.edits_sent, 3u);
  EXPECT_EQ(last.dose_edits, sum.edits_sent) << "the last frame shows the dose of the last edit";
  EXPECT_GE(sum.dose_revisions_shown, 2u);
  // The dose caught up within a bounded number of frames of the stick stopping.
  ASSERT_GT(final_dose_frame, 0u);
  EXPECT_LE(final_dose_frame - final_gantry_frame, 400u);
  // The isosurface seen from above turned with the gantry.
  const auto b0 = green_blob(before), b1 = green_blob(after);
  ASSERT_GT(b0.pixels, 100) << "the 50 % isosurface is not in view";
  ASSERT_GT(b1.pixels, 100);
  EXPECT_NEAR(axis_difference(b0.angle_deg, b1.angle_deg), last.gantry_deg - 270.0, 12.0)
      << "before " << b0.angle_deg << " after " << b1.angle_deg;
  EXPECT_GT(sum.input_to_photon_ms.count, 0u);
  EXPECT_GT(sum.dose_latency_ms.count, 0u);
}

TEST_F(InteractiveSessionTest, EngineKilledAndRestartedTheSessionGoesOnAndCatchesUp) {
  auto engine = test::start_engine(*scene_);
  const uint16_t port = engine->port();
  SessionOptions o = test::small_session(*engine);
  o.max_fps = 60;  // leave the cores to the engine's restart
  std::atomic<int> phase{0};
  std::atomic<uint64_t> frames{0}, frames_while_down{0};
  std::atomic<uint32_t> revision_before_kill{0}, revision_while_down{0}, edits_shown{0};
  std::atomic<bool> lost_seen{false}, up_again{false};
  InteractiveSession* self = nullptr;
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
    ++frames;
    if (phase == 0 && f.dose_revision > 0) {
      revision_before_kill = f.dose_revision;
      phase = 1;  // the test thread kills the engine
    }
    if (phase == 2) {
      if (!f.link_up) {
        lost_seen = true;
        ++frames_while_down;
        revision_while_down = f.dose_revision;
        if (frames_while_down == 3)  // steer while the engine is away
          self->command({ControlCommand::Kind::steer, SteerTarget::beam_gantry, {}, 30.0});
      }
    }
    if (phase == 3 && f.link_up) up_again = true;
    edits_shown = f.dose_edits;
    if (phase == 3 && up_again && f.dose_edits >= 1) self->stop();
  };
  InteractiveSession session(scene_->scene, o, SessionDevices{});
  self = &session;
  std::thread director([&] {
    auto wait_for = [&](auto cond) {
      const int64_t end = monotonic_ns() + 60'000'000'000;
      while (!cond() && monotonic_ns() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      return cond();
    };
    if (!wait_for([&] { return phase == 1; })) return session.stop();
    engine.reset();  // killed: its socket closes under the link
    phase = 2;
    if (!wait_for([&] { return frames_while_down >= 10; })) return session.stop();
    engine = test::start_engine(*scene_, port);
    phase = 3;
    if (!wait_for([&] { return edits_shown >= 1; })) session.stop();
  });
  const SessionSummary sum = session.run();
  director.join();
  EXPECT_TRUE(lost_seen) << "frames never showed the link as lost";
  EXPECT_GE(frames_while_down, 10u) << "rendering stalled while the engine was away";
  EXPECT_EQ(revision_while_down, revision_before_kill) << "the last good dose stays shown";
  EXPECT_TRUE(up_again);
  EXPECT_GE(sum.link_connects, 2u);
  // The edit made while the engine was away reached the new engine and its dose is shown.
  EXPECT_GE(edits_shown, 1u);
  EXPECT_GE(sum.edits_sent, 1u);
}

// A joystick that vanishes after some reports, once; it is absent for the first reopen.
class UnpluggedOnce final : public hid::HidTransport {
 public:
  UnpluggedOnce(std::unique_ptr<hid::HidTransport> inner, int reports)
      : inner_(std::move(inner)), left_(reports) {}
  const hid::HidDeviceInfo& info() const override { return inner_->info(); }
  std::span<const uint8_t> report_descriptor() const override {
    return inner_->report_descriptor();
  }
  hid::HidRead read(std::span<uint8_t> buffer, int timeout_ms) override {
    if (left_ <= 0) return {hid::HidIo::lost, 0, 0};
    const hid::HidRead r = inner_->read(buffer, timeout_ms);
    if (r.status == hid::HidIo::ok) --left_;
    return r;
  }
  int write(std::span<const uint8_t> r) override { return inner_->write(r); }
  int send_feature(std::span<const uint8_t> r) override { return inner_->send_feature(r); }
  int get_feature(std::span<uint8_t> r) override { return inner_->get_feature(r); }
  std::string last_error() const override { return "unplugged"; }

 private:
  std::unique_ptr<hid::HidTransport> inner_;
  int left_;
};

TEST_F(InteractiveSessionTest, JoystickUnpluggedAndReplugged) {
  auto engine = test::start_engine(*scene_);
  SessionOptions o = test::small_session(*engine);
  o.stop_when_inputs_end = true;
  o.settle_s = 0.3;
  auto script = std::make_shared<mocks::JoystickScript>(
      mocks::parse_joystick_script("0 x=1\n3.0 x=1\n", "held right"));
  const int64_t start = monotonic_ns();
  auto opens = std::make_shared<std::atomic<int>>(0);
  SessionDevices d;
  d.joystick = [script, start, opens]() -> std::unique_ptr<hid::HidTransport> {
    const int n = ++*opens;
    auto stick = std::make_unique<mocks::ScriptedJoystick>(*script, mocks::Pacing::recorded, start);
    if (n == 1) return std::make_unique<UnpluggedOnce>(std::move(stick), 60);  // ~0.5 s
    if (n == 2) throw InputError("/dev/hidraw-test", "no such device");
    return stick;
  };
  uint64_t frames_after_loss = 0;
  double gantry_at_loss = -1, gantry_end = 0;
  bool lost = false;
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
    if (!lost && opens->load() >= 2) {
      lost = true;
      gantry_at_loss = f.gantry_deg;
    }
    if (lost) ++frames_after_loss;
    gantry_end = f.gantry_deg;
  };
  InteractiveSession session(scene_->scene, o, d);
  const SessionSummary sum = session.run();
  EXPECT_GE(opens->load(), 3);
  EXPECT_NE(sum.devices.find("lost 1 times"), std::string::npos) << sum.devices;
  EXPECT_GT(frames_after_loss, 10u) << "the session stopped with the joystick";
  // Steering went on after the replug: the held stick kept turning the gantry.
  EXPECT_GT(std::fmod(gantry_end - gantry_at_loss + 360.0, 360.0), 20.0);
}

// A SpaceNavigator twisted and pushed, at 100 Hz: its translation and rotation reports
// (IDs 1 and 2) encoded through its own descriptor.
class TwistedSpaceNavigator final : public hid::HidTransport {
 public:
  TwistedSpaceNavigator()
      : codec_(hid::parse_report_descriptor(mocks::space_navigator_descriptor())) {
    info_.path = "/dev/hidraw-spacenav";
    info_.vendor_id = 0x046d;
    info_.product_id = 0xc626;
    state_.raw[int(hid::Axis::rz)] = int32_t(codec_.calibration(hid::Axis::rz).max);  // twist
    state_.raw[int(hid::Axis::z)] = int32_t(codec_.calibration(hid::Axis::z).min);    // pull
  }
  const hid::HidDeviceInfo& info() const override { return info_; }
  std::span<const uint8_t> report_descriptor() const override {
    return mocks::space_navigator_descriptor();
  }
  hid::HidRead read(std::span<uint8_t> buffer, int) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const size_t n = codec_.encode(state_, uint8_t(1 + (reports_++ % 2)), buffer);
    return {hid::HidIo::ok, n, monotonic_ns()};
  }
  int write(std::span<const uint8_t> r) override { return int(r.size()); }
  int send_feature(std::span<const uint8_t> r) override { return int(r.size()); }
  int get_feature(std::span<uint8_t>) override { return -1; }
  std::string last_error() const override { return ""; }

 private:
  hid::AxisDevice codec_;
  hid::HidDeviceInfo info_;
  hid::AxisState state_;
  uint64_t reports_ = 0;
};

TEST_F(InteractiveSessionTest, SixDofControllerOrbitsAndZoomsTheCamera) {
  auto engine = test::start_engine(*scene_);
  SessionOptions o = test::small_session(*engine);
  o.seconds = 1.5;
  double yaw = 0, distance0 = 0, distance = 0;
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
    if (distance0 == 0) distance0 = f.camera_distance_mm;
    yaw = f.camera_yaw_deg;
    distance = f.camera_distance_mm;
  };
  SessionDevices d;
  d.six_dof = [] { return std::make_unique<TwistedSpaceNavigator>(); };
  InteractiveSession session(scene_->scene, o, d);
  session.run();
  // Full twist at 45 deg/s for most of 1.5 s turns the orbit; pulling backs the camera off.
  EXPECT_GT(yaw, 20.0);
  EXPECT_LT(yaw, 80.0);
  EXPECT_GT(distance, distance0 * 1.05) << "pulling the cap did not zoom out";
}

// Still, the session refines the picture once, then casts the rays refinement left out a band
// of lattice rows a frame until every pixel has its own, then rests on that picture.
TEST_F(InteractiveSessionTest, AStillPictureIsCompletedToEveryPixelThenStands) {
  auto engine = test::start_engine(*scene_);
  SessionOptions o = test::small_session(*engine);
  o.dose_engine.reset();  // no dose arriving: nothing changes after the first frame
  o.complete_rows = 32;
  o.seconds = 1.5;
  std::vector<SessionFrame> frames;
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) { frames.push_back(f); };
  InteractiveSession session(scene_->scene, o, SessionDevices{});
  session.run();
  std::vector<SessionFrame> rendered;
  for (const SessionFrame& f : frames)
    if (!f.repeated) rendered.push_back(f);
  // 160 rows at a start spacing of 4: a lattice of 161 rows, 6 bands of 32.
  ASSERT_EQ(rendered.size(), 2u + 6u);
  EXPECT_EQ(rendered[0].spacing, 2);  // moving (the first frame)
  EXPECT_EQ(rendered[1].spacing, 1);  // refined
  for (size_t k = 0; k + 1 < rendered.size(); ++k)
    EXPECT_FALSE(rendered[k].every_pixel) << "frame " << k;
  EXPECT_TRUE(rendered.back().every_pixel);
  EXPECT_EQ(rendered.back().spacing, 1);
  ASSERT_GT(frames.size(), rendered.size());  // then the picture stands
  EXPECT_TRUE(frames.back().repeated);
  EXPECT_TRUE(frames.back().every_pixel);
}

// A head-tracked view renders only moving frames while the head moves, even between two of
// the tracker's samples; a head held still lets the picture refine and complete, once.
TEST_F(InteractiveSessionTest, AHeadHeldStillLetsTheTrackedViewComplete) {
  auto engine = test::start_engine(*scene_);
  for (const bool still : {false, true}) {
    SessionOptions o = test::small_session(*engine, 192, 96);
    o.dose_engine.reset();
    o.view.view = SessionDescription::View::screen;
    o.view.screen_lower_left = {-260, -130, 0};
    o.view.screen_lower_right = {260, -130, 0};
    o.view.screen_upper_left = {-260, 130, 0};
    o.complete_rows = 32;
    o.seconds = 1.5;
    mocks::HeadMotion motion;
    if (still) motion.sway_mm = motion.yaw_deg = motion.pitch_deg = 0.0;
    SessionDevices d;
    const int64_t start = monotonic_ns();
    d.head_tracker = [start, motion]() -> std::unique_ptr<hid::HidTransport> {
      return std::make_unique<mocks::SimulatedHeadTracker>(motion, mocks::Pacing::recorded, start);
    };
    int tracked = 0, fine = 0, completed = 0;
    SessionFrame last;
    o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
      if (f.head_sample_ns > 0 && !f.repeated) {
        ++tracked;
        fine += f.spacing == 1;
        completed += f.every_pixel;
      }
      last = f;
    };
    InteractiveSession session(scene_->scene, o, d);
    session.run();
    SCOPED_TRACE(still ? "held still" : "moving");
    if (!still) {
      EXPECT_GT(tracked, 20);
      EXPECT_EQ(fine, 0);  // never refined while the head moves
      EXPECT_EQ(completed, 0);
    } else {
      EXPECT_EQ(completed, 1);
      EXPECT_TRUE(last.every_pixel);
      EXPECT_TRUE(last.repeated);
    }
  }
}

TEST_F(InteractiveSessionTest, HeadlessSinksHoldEveryFramePresented) {
  auto engine = test::start_engine(*scene_);
  SessionOptions o = test::small_session(*engine, 96, 64);
  o.view.stereo = SessionDescription::Stereo::anaglyph;
  o.max_frames = 5;
  const auto dir = std::filesystem::temp_directory_path() / "vista_session_sinks";
  std::filesystem::remove_all(dir);
  PngSequenceSink png(dir);
  Y4mSink y4m(dir / "session.y4m", 96, 64, 10);
  o.sinks = {&png, &y4m};
  std::vector<RgbImage> seen;
  o.on_frame = [&](const SessionFrame&, const RgbImage& img) { seen.push_back(img); };
  InteractiveSession session(scene_->scene, o, SessionDevices{});
  const SessionSummary sum = session.run();
  ASSERT_EQ(sum.frames, 5u);
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(sum.sink_frames_written, 5u);  // fewer than the queue's buffers: none dropped
  EXPECT_EQ(sum.sink_frames_dropped, 0u);
  const Y4mVideo video = read_y4m(dir / "session.y4m");
  ASSERT_EQ(video.frames.size(), 5u);
  for (uint64_t k = 0; k < 5; ++k) {
    const RgbImage p = read_png(png.path_of(k));
    EXPECT_EQ(p.rgb, seen[k].rgb) << "frame " << k;
    int worst = 0;
    for (size_t i = 0; i < p.rgb.size(); ++i)
      worst = std::max(worst, std::abs(int(p.rgb[i]) - int(video.frames[k].rgb[i])));
    EXPECT_LE(worst, 8) << "frame " << k;
  }
  std::filesystem::remove_all(dir);
}

// A sink that holds its first frame until the display has presented the last one: were
// presentation to wait for a sink, the session would never get there (the gate gives up after
// 60 s and says so).
class GatedSink final : public FrameSink {
 public:
  std::atomic<bool> open{false}, gave_up{false};
  std::vector<uint64_t> indices;  // the sink thread's only
  void present(const RgbImage&, uint64_t index) override {
    for (int ms = 0; !open.load() && ms < 60'000; ++ms)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (!open.load()) gave_up = true;
    indices.push_back(index);
  }
};

TEST_F(InteractiveSessionTest, PresentationNeverWaitsForASlowSink) {
  auto engine = test::start_engine(*scene_);
  SessionOptions o = test::small_session(*engine, 64, 48);
  constexpr uint64_t kFrames = 20;
  o.max_frames = kFrames;
  GatedSink sink;
  o.sinks = {&sink};
  uint64_t shown = 0;
  o.on_frame = [&](const SessionFrame&, const RgbImage&) {
    if (++shown == kFrames) sink.open = true;
  };
  InteractiveSession session(scene_->scene, o, SessionDevices{});
  const SessionSummary sum = session.run();
  EXPECT_FALSE(sink.gave_up.load()) << "the display waited for the sink";
  EXPECT_EQ(sum.frames, kFrames);
  // The first frame held the writer; the queue's other buffers took the next frames, and the
  // rest found none free.
  EXPECT_EQ(sum.sink_frames_written, SinkQueue::kBuffers);
  EXPECT_EQ(sum.sink_frames_dropped, kFrames - SinkQueue::kBuffers);
  ASSERT_EQ(sink.indices.size(), SinkQueue::kBuffers);
  for (size_t k = 0; k < sink.indices.size(); ++k) EXPECT_EQ(sink.indices[k], k);
}

// A sink that fails ends the session with its error; what it wrote before stays.
class FailingSink final : public FrameSink {
 public:
  uint64_t calls = 0;
  std::atomic<uint64_t> shown{0}, shown_at_failure{0};
  void present(const RgbImage&, uint64_t) override {
    if (++calls < 3) return;
    shown_at_failure = shown.load();
    throw InputError("/dev/full", "no space left on the device");
  }
};

TEST_F(InteractiveSessionTest, AFailingSinkEndsTheSessionWithItsError) {
  auto engine = test::start_engine(*scene_);
  SessionOptions o = test::small_session(*engine, 64, 48);
  o.seconds = 60;  // a guard only: the failure is to end the session long before
  FailingSink sink;
  o.sinks = {&sink};
  o.on_frame = [&](const SessionFrame&, const RgbImage&) { ++sink.shown; };
  InteractiveSession session(scene_->scene, o, SessionDevices{});
  try {
    session.run();
    ADD_FAILURE() << "the sink's failure was not reported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no space left"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sink.calls, 3u);  // nothing offered after the failure reaches the sink
  // The display looks for a failure after each frame it presents (a margin for the writer
  // being preempted between its count and its failure; running on to the guard is thousands).
  EXPECT_LE(sink.shown.load(), sink.shown_at_failure.load() + 100) << "ran on after the failure";
}

}  // namespace
}  // namespace vista
