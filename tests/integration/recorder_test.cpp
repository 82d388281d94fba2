// `vista record` on simulated devices: a scripted joystick, a simulated pose tracker and a fake
// V4L2 device are recorded for a second; the hid-recorder file replays through the decoders,
// and every video frame is one of the source frames with the tracker's pose at its time.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/monotonic_clock.h"
#include "drivers/hid/axis_device.h"
#include "firmware-host/session/recorder.h"
#include "io/data_directory.h"
#include "io/hid_recording.h"
#include "io/plus_sequence.h"
#include "mocks/fake_v4l2_device.h"
#include "mocks/simulated_devices.h"
#include "tests/support/shared_sequences.h"

namespace vista {
namespace {

TEST(Recorder, SimulatedSessionRecordsAndReplays) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  const PlusSequence& source = *test::spine_phantom();
  const int64_t t0 = monotonic_ns();
  mocks::FakeV4l2Device camera(source, "/dev/video7", mocks::Pacing::recorded, t0);
  camera.set_loop(true);
  const mocks::HeadMotion motion;
  RecordOptions o;
  o.hid_paths = {"sim:joystick", "sim:tracker"};
  o.probe_tracker = "sim:tracker";
  o.video = "/dev/video7";
  o.v4l2 = &camera;
  o.seconds = 1.0;
  o.output = std::filesystem::temp_directory_path() / "vista_recorder_test";
  o.progress = [](const std::string&) {};
  o.open_hid = [&](const std::string& path) -> std::unique_ptr<hid::HidTransport> {
    if (path == "sim:joystick") {
      return std::make_unique<mocks::ScriptedJoystick>(
          mocks::parse_joystick_script("0 x=-1\n1 x=1\n", "s"), mocks::Pacing::recorded, t0);
    }
    return std::make_unique<mocks::SimulatedHeadTracker>(motion, mocks::Pacing::recorded, t0);
  };
  const RecordSummary s = record_session(o);
  ASSERT_EQ(s.events.size(), 2u);
  EXPECT_GT(s.events[0], 100u);  // 125 Hz for 1 s
  EXPECT_GT(s.events[1], 200u);  // 250 Hz
  EXPECT_GT(s.frames, 5u);       // the recording runs at about 11 frames per second

  const HidRecording rec = read_hid_recording(s.hid_file.string());
  ASSERT_EQ(rec.devices.size(), 2u);
  EXPECT_EQ(rec.devices[0].vendor_id, 0x046D);
  const hid::AxisDevice stick(hid::parse_report_descriptor(rec.devices[0].descriptor));
  float last_x = -2;
  for (const auto& e : rec.events) {
    if (e.device != 0) continue;
    hid::AxisState st;
    ASSERT_EQ(stick.decode(e.report, e.t_ns, &st), hid::ReportStatus::ok);
    EXPECT_GE(st.value[int(hid::Axis::x)], last_x - 1e-6f);  // the scripted sweep only rises
    last_x = st.value[int(hid::Axis::x)];
  }

  const PlusSequence video = read_plus_sequence(s.video_file);
  ASSERT_EQ(video.frames.size(), s.frames);
  EXPECT_EQ(video.width, source.width);
  for (size_t k = 0; k < video.frames.size(); ++k) {
    const auto px = video.frame_pixels(k), want = source.frame_pixels(k % source.frames.size());
    EXPECT_TRUE(std::equal(px.begin(), px.end(), want.begin())) << "frame " << k;
    const PlusTransform& t = video.frames[k].transforms.at("ProbeToTracker");
    if (!t.valid) continue;  // the first frame can precede the first pose
    // The recorded time is relative to the recorder's start, a little after t0.
    const Pose p = pose_from_matrix(t.matrix);
    const Pose expected =
        mocks::simulated_head_pose(motion, double(camera.frame_time(k) - t0) * 1e-9);
    EXPECT_LT(glm::length(p.position - expected.position), 0.1) << "frame " << k;
  }
  EXPECT_LE(s.frames_without_pose, 1u);
  std::filesystem::remove_all(o.output);
}

}  // namespace
}  // namespace vista
