// Joystick and 6-DoF controller decoding through the descriptor: calibration and dead zones
// with known answers, hat and buttons, per-report updates, and bad reports that change nothing.
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "drivers/hid/axis_device.h"
#include "mocks/reference_descriptors.h"

namespace vista::hid {
namespace {

AxisDevice extreme() {
  return AxisDevice(parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
}
AxisDevice space_navigator() {
  return AxisDevice(parse_report_descriptor(mocks::space_navigator_descriptor()));
}

// An Extreme 3D Pro report assembled by hand from its published layout.
std::array<uint8_t, 7> extreme_report(int x, int y, int hat, int twist, int throttle, int buttons) {
  return {uint8_t(x),
          uint8_t((x >> 8) | (y << 2)),
          uint8_t((y >> 6) | (hat << 4)),
          uint8_t(twist),
          uint8_t(buttons),
          uint8_t(throttle),
          uint8_t(buttons >> 8)};
}

TEST(AxisDevice, Extreme3dProControls) {
  const AxisDevice dev = extreme();
  EXPECT_EQ(dev.device_class(), DeviceClass::joystick);
  for (Axis a : {Axis::x, Axis::y, Axis::rz, Axis::slider})
    EXPECT_TRUE(dev.has_axis(a)) << axis_name(a);
  EXPECT_FALSE(dev.has_axis(Axis::z));
  EXPECT_TRUE(dev.has_hat());
  EXPECT_EQ(dev.button_count(), 12);

  AxisState s;
  const auto r = extreme_report(1023, 0, 2, 128, 255, (1 << 0) | (1 << 11));
  ASSERT_EQ(dev.decode(r, 42, &s), ReportStatus::ok);
  EXPECT_EQ(s.t_ns, 42);
  EXPECT_EQ(s.raw[int(Axis::x)], 1023);
  EXPECT_FLOAT_EQ(s.value[int(Axis::x)], 1.0f);
  EXPECT_FLOAT_EQ(s.value[int(Axis::y)], -1.0f);
  EXPECT_NEAR(s.value[int(Axis::rz)], (128 - 127.5) / 127.5, 1e-6);
  EXPECT_FLOAT_EQ(s.value[int(Axis::slider)], 1.0f);
  EXPECT_EQ(s.hat, 2);  // east, in eighths clockwise from up
  EXPECT_EQ(s.buttons, (1ull << 0) | (1ull << 11));
  EXPECT_EQ(s.out_of_range, 0u);

  // Hat value 8 is outside 0..7: the null state, centred.
  ASSERT_EQ(dev.decode(extreme_report(512, 512, 8, 0, 0, 0), 43, &s), ReportStatus::ok);
  EXPECT_EQ(s.hat, -1);
  EXPECT_EQ(s.buttons, 0u);
}

TEST(AxisDevice, CalibrationAndDeadZoneHaveKnownAnswers) {
  AxisDevice dev = extreme();
  // A stick whose centre rests at 500 and that only reaches 20..1000.
  dev.set_calibration(Axis::x, {20, 500, 1000, 0.1, false});
  AxisState s;
  auto x_at = [&](int raw) {
    EXPECT_EQ(dev.decode(extreme_report(raw, 512, 8, 0, 0, 0), 0, &s), ReportStatus::ok);
    return s.value[int(Axis::x)];
  };
  EXPECT_FLOAT_EQ(x_at(500), 0.0f);
  EXPECT_FLOAT_EQ(x_at(540), 0.0f);  // 40/500 = 8 % of the half range: inside the dead zone
  EXPECT_NEAR(x_at(750), (0.5 - 0.1) / 0.9, 1e-6);   // half way up
  EXPECT_NEAR(x_at(260), -(0.5 - 0.1) / 0.9, 1e-6);  // half way down (240 of 480)
  EXPECT_FLOAT_EQ(x_at(1000), 1.0f);
  EXPECT_FLOAT_EQ(x_at(1023), 1.0f);  // beyond the calibrated end: clamped
  EXPECT_FLOAT_EQ(x_at(0), -1.0f);
  // Continuous at the edge of the dead zone.
  EXPECT_NEAR(x_at(551), (51.0 / 500 - 0.1) / 0.9, 1e-6);
  EXPECT_LT(x_at(551), 0.003f);
  AxisCalibration inverted = dev.calibration(Axis::x);
  inverted.invert = true;
  dev.set_calibration(Axis::x, inverted);
  EXPECT_FLOAT_EQ(x_at(1000), -1.0f);
}

TEST(AxisDevice, EncodeDecodeRoundTrip) {
  const AxisDevice dev = extreme();
  std::mt19937 rng(11);
  for (int k = 0; k < 500; ++k) {
    AxisState in;
    in.raw[int(Axis::x)] = int32_t(rng() % 1024);
    in.raw[int(Axis::y)] = int32_t(rng() % 1024);
    in.raw[int(Axis::rz)] = int32_t(rng() % 256);
    in.raw[int(Axis::slider)] = int32_t(rng() % 256);
    in.hat = int(rng() % 9) - 1;
    in.buttons = rng() & 0xFFF;
    uint8_t buf[16];
    ASSERT_EQ(dev.encode(in, 0, buf), 7u);
    AxisState out;
    ASSERT_EQ(dev.decode(std::span(buf, 7), 0, &out), ReportStatus::ok);
    for (Axis a : {Axis::x, Axis::y, Axis::rz, Axis::slider})
      EXPECT_EQ(out.raw[int(a)], in.raw[int(a)]);
    EXPECT_EQ(out.hat, in.hat);
    EXPECT_EQ(out.buttons, in.buttons);
  }
}

// A stick with one axis and two array button slots whose logical range reaches 2^31 - 1 (as
// a fuzzed descriptor did): buttons encode by the inverse lookup, not by walking the range, and
// decode back. Usages as a Minimum/Maximum range, and as a list.
std::vector<uint8_t> wide_array_buttons(bool range) {
  std::vector<uint8_t> d = {0x05, 0x01, 0x09, 0x04, 0xA1, 0x01,        // GD, Joystick, Application
                            0x09, 0x30, 0x15, 0x00, 0x26, 0xFF, 0x03,  // X, logical 0..1023
                            0x75, 0x10, 0x95, 0x01, 0x81, 0x02,        // 16 bits, variable
                            0x05, 0x09};                               // Button page
  if (range) {
    d.insert(d.end(), {0x19, 0x01, 0x29, 0x08});  // Usage Minimum 1, Maximum 8
  } else {
    d.insert(d.end(), {0x09, 0x03, 0x09, 0x05});  // Usage 3, Usage 5
  }
  d.insert(d.end(), {0x15, 0x01, 0x27, 0xFF, 0xFF, 0xFF, 0x7F,  // logical 1..2^31 - 1
                     0x75, 0x20, 0x95, 0x02, 0x81, 0x00,        // 2 x 32 bits, array
                     0xC0});
  return d;
}

TEST(AxisDevice, ArrayButtonsOverAWideLogicalRangeRoundTrip) {
  for (bool range : {true, false}) {
    SCOPED_TRACE(range ? "usage range" : "usage list");
    const AxisDevice dev(parse_report_descriptor(wide_array_buttons(range)));
    AxisState in;
    in.raw[int(Axis::x)] = 700;
    in.buttons = (1u << 2) | (1u << 4);  // buttons 3 and 5
    uint8_t buf[16];
    ASSERT_EQ(dev.encode(in, 0, buf), 10u);
    // Array values count from the logical minimum: button 3 is 3 in the range, 1 in the list.
    EXPECT_EQ(buf[2], range ? 3 : 1);
    EXPECT_EQ(buf[6], range ? 5 : 2);
    AxisState out;
    ASSERT_EQ(dev.decode(std::span(buf, 10), 0, &out), ReportStatus::ok);
    EXPECT_EQ(out.raw[int(Axis::x)], 700);
    EXPECT_EQ(out.buttons, in.buttons);
    // A button the field cannot carry is left out rather than searched for.
    in.buttons = 1u << 9;
    ASSERT_EQ(dev.encode(in, 0, buf), 10u);
    ASSERT_EQ(dev.decode(std::span(buf, 10), 0, &out), ReportStatus::ok);
    EXPECT_EQ(out.buttons, 0u);
  }
}

TEST(AxisDevice, SpaceNavigatorMergesSeparateTranslationAndRotationReports) {
  const AxisDevice dev = space_navigator();
  EXPECT_EQ(dev.device_class(), DeviceClass::multi_axis);
  AxisState s;
  const uint8_t translation[7] = {1, 0x5E, 0x01, 0xA2, 0xFE, 0x00, 0x00};  // 350, -350, 0
  const uint8_t rotation[7] = {2, 0xAF, 0x00, 0x00, 0x00, 0x51, 0xFF};     // 175, 0, -175
  const uint8_t buttons[3] = {3, 0x02, 0x00};
  ASSERT_EQ(dev.decode(translation, 1, &s), ReportStatus::ok);
  ASSERT_EQ(dev.decode(rotation, 2, &s), ReportStatus::ok);
  ASSERT_EQ(dev.decode(buttons, 3, &s), ReportStatus::ok);
  const SixDofMotion m = six_dof_motion(s);
  EXPECT_FLOAT_EQ(m.translation[0], 1.0f);
  EXPECT_FLOAT_EQ(m.translation[1], -1.0f);
  EXPECT_FLOAT_EQ(m.translation[2], 0.0f);
  EXPECT_FLOAT_EQ(m.rotation[0], 0.5f);
  EXPECT_FLOAT_EQ(m.rotation[1], 0.0f);
  EXPECT_FLOAT_EQ(m.rotation[2], -0.5f);
  EXPECT_EQ(s.buttons, 2u);
  EXPECT_EQ(s.reports, 3u);
}

TEST(AxisDevice, BadReportsChangeNothing) {
  const AxisDevice dev = space_navigator();
  AxisState s;
  const uint8_t good[7] = {1, 100, 0, 0, 0, 0, 0};
  ASSERT_EQ(dev.decode(good, 1, &s), ReportStatus::ok);
  const AxisState before = s;
  EXPECT_EQ(dev.decode(std::span<const uint8_t>(), 2, &s), ReportStatus::empty);
  const uint8_t unknown[7] = {9, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(dev.decode(unknown, 2, &s), ReportStatus::unknown_report_id);
  EXPECT_EQ(dev.decode(std::span(good, 4), 2, &s), ReportStatus::too_short);
  EXPECT_EQ(s.t_ns, before.t_ns);
  EXPECT_EQ(s.raw, before.raw);
  EXPECT_EQ(s.reports, before.reports);
  // A value outside -350..350 without a null state is clamped and counted.
  const uint8_t wild[7] = {1, 0xE8, 0x03, 0, 0, 0, 0};  // 1000
  ASSERT_EQ(dev.decode(wild, 3, &s), ReportStatus::ok);
  EXPECT_FLOAT_EQ(s.value[0], 1.0f);
  EXPECT_EQ(s.out_of_range, 1u);
}

TEST(AxisDevice, DescriptorWithoutControlsIsRefused) {
  const uint8_t vendor_only[] = {0x06, 0x00, 0xFF, 0x09, 0x01, 0xA1, 0x01, 0x75,
                                 0x08, 0x95, 0x04, 0x09, 0x02, 0x81, 0x02, 0xC0};
  EXPECT_THROW(AxisDevice(parse_report_descriptor(vendor_only), "/dev/hidraw9"), InputError);
}

}  // namespace
}  // namespace vista::hid
