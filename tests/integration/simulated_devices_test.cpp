// Simulated devices: the head tracker's pose function has its known values and comes through
// the pose-tracker decoder within the report's resolution; joystick scripts interpolate with
// known answers, refuse bad lines by number, and play through the Extreme 3D Pro decoder.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "mocks/reference_descriptors.h"
#include "mocks/simulated_devices.h"

namespace vista::mocks {
namespace {

using hid::Axis;

TEST(SimulatedHeadTracker, PoseFunctionKnownValues) {
  const HeadMotion m;
  const Pose p0 = simulated_head_pose(m, 0);
  EXPECT_NEAR(glm::length(p0.position - m.centre), 0, 1e-12);
  EXPECT_LT(angle_between(p0.orientation, glm::dquat(1, 0, 0, 0)), 1e-12);
  const Pose q = simulated_head_pose(m, 1.25);  // a quarter of the 0.2 Hz sway
  EXPECT_NEAR(q.position.x, m.centre.x + 40, 1e-9);
  const Pose again = simulated_head_pose(m, 10.0 + 1.25);  // 10 s: a whole number of every period
  EXPECT_NEAR(glm::length(again.position - q.position), 0, 1e-9);
}

TEST(SimulatedHeadTracker, ReportsDecodeToThePoseFunction) {
  const HeadMotion m;
  SimulatedHeadTracker t(m, Pacing::fastest, 0, 1.0);
  const hid::PoseTrackerDecoder dec(hid::parse_report_descriptor(t.report_descriptor()));
  uint8_t buf[64];
  int count = 0;
  for (;;) {
    const hid::HidRead r = t.read(buf, 0);
    if (r.status == hid::HidIo::ended) break;
    ASSERT_EQ(r.status, hid::HidIo::ok);
    EXPECT_EQ(r.t_ns, int64_t(count) * 4'000'000);  // 250 Hz
    hid::PoseReport p;
    ASSERT_EQ(dec.decode(std::span(buf, r.size), &p), hid::PoseReportStatus::ok);
    const Pose want = simulated_head_pose(m, double(count) / 250);
    EXPECT_LT(glm::length(p.pose.position - want.position), 0.01);
    EXPECT_LT(angle_between(p.pose.orientation, want.orientation), 2e-4);
    ++count;
  }
  EXPECT_EQ(count, 251);  // 0 .. 1 s inclusive
}

const char* kScript =
    "# sweep right, press the trigger, look east\n"
    "0.0  x=0 y=-1 slider=1\n"
    "1.0  x=1 button1=1\n"
    "2.0  x=-1 hat=E   # back to the left\n"
    "3.0  button1=0 hat=C y=1\n";

TEST(JoystickScript, InterpolatesAxesAndHoldsButtonsAndHat) {
  const JoystickScript s = parse_joystick_script(kScript, "sweep.txt");
  ASSERT_EQ(s.keys.size(), 4u);
  EXPECT_DOUBLE_EQ(s.duration_s(), 3.0);
  EXPECT_FLOAT_EQ(s.at(0.25).value[int(Axis::x)], 0.25f);
  EXPECT_FLOAT_EQ(s.at(1.5).value[int(Axis::x)], 0.0f);
  EXPECT_FLOAT_EQ(s.at(1.75).value[int(Axis::x)], -0.5f);
  EXPECT_FLOAT_EQ(s.at(1.5).value[int(Axis::y)], 0.0f);  // -1 at 0 s to 1 at 3 s
  EXPECT_FLOAT_EQ(s.at(9.0).value[int(Axis::y)], 1.0f);  // held after the end
  EXPECT_FLOAT_EQ(s.at(2.0).value[int(Axis::slider)], 1.0f);
  EXPECT_EQ(s.at(0.5).buttons, 0u);
  EXPECT_EQ(s.at(1.0).buttons, 1u);
  EXPECT_EQ(s.at(2.9).buttons, 1u);
  EXPECT_EQ(s.at(3.0).buttons, 0u);
  EXPECT_EQ(s.at(1.9).hat, -1);
  EXPECT_EQ(s.at(2.5).hat, 2);
  EXPECT_EQ(s.at(3.5).hat, -1);
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_joystick_script(text, "bad.txt");
    FAIL() << "accepted " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(JoystickScript, BadLinesAreRefusedWithTheirNumber) {
  expect_error("0 x=0\n1 x=1\n0.5 x=0\n", "bad.txt:3: keyframe times must increase");
  expect_error("0 q=1\n", "bad.txt:1: unknown control 'q'");
  expect_error("0 x=2\n", "outside -1..1");
  expect_error("0 x\n", "expected control=value");
  expect_error("0 hat=UP\n", "is not one of");
  expect_error("0 button0=1\n", "no such button");
  expect_error("0 button2=yes\n", "must be 0 or 1");
  expect_error("soon x=1\n", "bad.txt:1: time");
  expect_error("# nothing\n", "no keyframes");
}

TEST(ScriptedJoystick, PlaysThroughTheExtreme3dProDecoder) {
  ScriptedJoystick t(parse_joystick_script(kScript, "sweep.txt"), Pacing::fastest, 0);
  EXPECT_EQ(t.info().vendor_id, 0x046D);
  const hid::AxisDevice dev(hid::parse_report_descriptor(t.report_descriptor()));
  const JoystickScript s = parse_joystick_script(kScript, "sweep.txt");
  uint8_t buf[64];
  hid::AxisState st;
  int count = 0;
  for (;; ++count) {
    const hid::HidRead r = t.read(buf, 0);
    if (r.status == hid::HidIo::ended) break;
    ASSERT_EQ(dev.decode(std::span(buf, r.size), r.t_ns, &st), hid::ReportStatus::ok);
    const hid::AxisState want = s.at(double(count) / 125);
    EXPECT_NEAR(st.value[int(Axis::x)], want.value[int(Axis::x)], 1.0 / 511);
    EXPECT_NEAR(st.value[int(Axis::slider)], want.value[int(Axis::slider)], 1.0 / 127);
    EXPECT_EQ(st.buttons, want.buttons);
    EXPECT_EQ(st.hat, want.hat);
  }
  EXPECT_EQ(count, 407);  // 3.25 s at 125 Hz, both ends included
}

}  // namespace
}  // namespace vista::mocks
