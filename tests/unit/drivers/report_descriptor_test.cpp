// The HID report descriptor parser against hand-decoded descriptors and the HID 1.11 rules
// (usage pages at the main item, signedness of logical ranges, push/pop), field extraction
// against bit formulas written from the devices' published report layouts, and bad input.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "core/error.h"
#include "drivers/hid/report_descriptor.h"
#include "mocks/reference_descriptors.h"

namespace vista::hid {
namespace {

ReportDescriptor parse(std::vector<uint8_t> b) {
  return parse_report_descriptor(b);
}

TEST(ReportDescriptor, Extreme3dProLayout) {
  const ReportDescriptor d = parse_report_descriptor(mocks::extreme_3d_pro_descriptor());
  EXPECT_FALSE(d.uses_report_ids);
  EXPECT_EQ(d.top_application, usage(page::generic_desktop, desktop::joystick));
  EXPECT_EQ(d.report_bytes(ReportKind::input, 0), 7u);
  EXPECT_EQ(d.max_report_length(ReportKind::input), 7u);
  ASSERT_EQ(d.fields.size(), 7u);
  const ReportField& xy = d.fields[0];
  EXPECT_EQ(xy.bit_offset, 0u);
  EXPECT_EQ(xy.bit_size, 10);
  EXPECT_EQ(xy.count, 2);
  EXPECT_EQ(xy.logical_max, 1023);
  EXPECT_EQ(xy.usage_of_element(1), usage(page::generic_desktop, desktop::y));
  const ReportField& hat = d.fields[1];
  EXPECT_EQ(hat.bit_offset, 20u);
  EXPECT_TRUE(hat.flags & flag::null_state);
  EXPECT_EQ(hat.physical_max, 315);
  EXPECT_EQ(hat.unit, 0x14u);
  const ReportField& buttons = d.fields[3];
  EXPECT_EQ(buttons.bit_offset, 32u);
  EXPECT_TRUE(buttons.usage_range);
  EXPECT_EQ(buttons.usage_of_element(7), usage(page::button, 8));
  EXPECT_EQ(d.fields[4].bit_offset, 40u);  // throttle
  EXPECT_EQ(d.fields[5].usage_of_element(3), usage(page::button, 12));
  EXPECT_TRUE(d.fields[6].is_constant());
  EXPECT_EQ(d.fields[6].bit_offset, 52u);
}

TEST(ReportDescriptor, SpaceNavigatorSignedRelativeReports) {
  const ReportDescriptor d = parse_report_descriptor(mocks::space_navigator_descriptor());
  EXPECT_TRUE(d.uses_report_ids);
  EXPECT_EQ(d.report_bytes(ReportKind::input, 1), 6u);
  EXPECT_EQ(d.report_bytes(ReportKind::input, 2), 6u);
  EXPECT_EQ(d.report_bytes(ReportKind::input, 3), 2u);
  EXPECT_EQ(d.report_bytes(ReportKind::input, 4), 0u);
  EXPECT_EQ(d.max_report_length(ReportKind::input), 7u);
  const ReportField& t = d.fields[0];
  EXPECT_EQ(t.report_id, 1);
  EXPECT_EQ(t.logical_min, -350);
  EXPECT_EQ(t.logical_max, 350);
  EXPECT_EQ(t.physical_min, -1400);
  EXPECT_TRUE(t.is_relative());
  EXPECT_EQ(d.fields[1].report_id, 2);
  EXPECT_EQ(d.fields[1].bit_offset, 0u);  // each report ID counts its own bits
  EXPECT_EQ(d.fields[1].usage_of_element(2), usage(page::generic_desktop, desktop::rz));
}

TEST(ReportDescriptor, LogicalMaximumIsUnsignedWhenTheMinimumIsNotNegative) {
  // Logical Minimum 0, Logical Maximum 0xFF (one byte): 255, not -1.
  const auto d =
      parse({0x05, 0x01, 0x09, 0x30, 0x15, 0x00, 0x25, 0xFF, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02});
  EXPECT_EQ(d.fields[0].logical_max, 255);
  EXPECT_FALSE(d.fields[0].is_signed());
  // Logical Minimum -1 (0xFF): the maximum 0x7F stays 127 and the field is signed.
  const auto s =
      parse({0x05, 0x01, 0x09, 0x30, 0x15, 0xFF, 0x25, 0x7F, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02});
  EXPECT_EQ(s.fields[0].logical_min, -1);
  EXPECT_EQ(s.fields[0].logical_max, 127);
}

TEST(ReportDescriptor, UsagePageAppliesAtTheMainItemAndExtendedUsagesKeepTheirs) {
  // Usage (0x30) written before Usage Page (Generic Desktop); a 4-byte usage names its page.
  const auto d = parse({0x09, 0x30, 0x0B, 0x01, 0x00, 0x09, 0x00, 0x05, 0x01, 0x15, 0x00, 0x25,
                        0x01, 0x75, 0x01, 0x95, 0x02, 0x81, 0x02, 0x95, 0x06, 0x81, 0x01});
  EXPECT_EQ(d.fields[0].usages[0], usage(page::generic_desktop, desktop::x));
  EXPECT_EQ(d.fields[0].usages[1], usage(page::button, 1));
}

TEST(ReportDescriptor, PushAndPopRestoreGlobals) {
  const auto d = parse({0x05, 0x01, 0x15, 0x00, 0x26, 0xFF, 0x03, 0x75, 0x0A, 0x95, 0x01,
                        0xA4, 0x75, 0x04, 0x25, 0x07, 0x09, 0x39, 0x81, 0x02, 0xB4, 0x09,
                        0x30, 0x81, 0x02, 0x95, 0x02, 0x75, 0x01, 0x81, 0x01});
  ASSERT_EQ(d.fields.size(), 3u);
  EXPECT_EQ(d.fields[0].bit_size, 4);
  EXPECT_EQ(d.fields[0].logical_max, 7);
  EXPECT_EQ(d.fields[1].bit_size, 10);  // popped
  EXPECT_EQ(d.fields[1].logical_max, 1023);
  EXPECT_EQ(d.fields[1].bit_offset, 4u);
  EXPECT_EQ(d.report_bytes(ReportKind::input, 0), 2u);
}

TEST(ReportDescriptor, LongItemsAreSkipped) {
  const auto d = parse({0xFE, 0x02, 0x10, 0xAA, 0xBB, 0x05, 0x01, 0x09, 0x30, 0x15, 0x00, 0x25,
                        0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02});
  EXPECT_EQ(d.fields.size(), 1u);
}

// Bit layout of the Extreme 3D Pro's 7-byte report, written out by hand from its published
// format (X = byte 0 + low 2 bits of byte 1, Y = high 6 bits of byte 1 + low nibble of byte 2,
// hat = high nibble of byte 2, twist = byte 3, buttons 1-8 = byte 4, throttle = byte 5,
// buttons 9-12 = low nibble of byte 6).
TEST(FieldValue, MatchesHandWrittenBitFormulasOnRandomReports) {
  const ReportDescriptor d = parse_report_descriptor(mocks::extreme_3d_pro_descriptor());
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    uint8_t r[7];
    for (auto& b : r) b = uint8_t(rng());
    int64_t x, y, hat, twist, b1, throttle, b9;
    ASSERT_TRUE(field_value(r, d.fields[0], 0, &x));
    ASSERT_TRUE(field_value(r, d.fields[0], 1, &y));
    ASSERT_TRUE(field_value(r, d.fields[1], 0, &hat));
    ASSERT_TRUE(field_value(r, d.fields[2], 0, &twist));
    ASSERT_TRUE(field_value(r, d.fields[3], 0, &b1));
    ASSERT_TRUE(field_value(r, d.fields[4], 0, &throttle));
    ASSERT_TRUE(field_value(r, d.fields[5], 3, &b9));
    EXPECT_EQ(x, ((r[1] & 0x03) << 8) | r[0]);
    EXPECT_EQ(y, ((r[2] & 0x0F) << 6) | (r[1] >> 2));
    EXPECT_EQ(hat, r[2] >> 4);
    EXPECT_EQ(twist, r[3]);
    EXPECT_EQ(b1, r[4] & 1);
    EXPECT_EQ(throttle, r[5]);
    EXPECT_EQ(b9, (r[6] >> 3) & 1);  // button 12
  }
}

TEST(FieldValue, SignExtendsNegativeLogicalRanges) {
  const ReportDescriptor d = parse_report_descriptor(mocks::space_navigator_descriptor());
  const uint8_t data[6] = {0xA2, 0xFE, 0x5E, 0x01, 0xFF, 0xFF};  // -350, 350, -1
  int64_t v;
  ASSERT_TRUE(field_value(data, d.fields[0], 0, &v));
  EXPECT_EQ(v, -350);
  ASSERT_TRUE(field_value(data, d.fields[0], 1, &v));
  EXPECT_EQ(v, 350);
  ASSERT_TRUE(field_value(data, d.fields[0], 2, &v));
  EXPECT_EQ(v, -1);
  EXPECT_FALSE(field_value(std::span(data, 5), d.fields[0], 2, &v));  // too short
  EXPECT_FALSE(field_value(data, d.fields[0], 3, &v));                // no such element
}

TEST(FieldValue, PutThenGetRoundTripsEveryWidthAndOffset) {
  std::mt19937 rng(3);
  for (int bits = 1; bits <= 32; ++bits) {
    for (int offset = 0; offset < 16; ++offset) {
      ReportField f;
      f.bit_offset = uint32_t(offset);
      f.bit_size = uint16_t(bits);
      f.count = 3;
      f.logical_min = bits > 1 ? -(int64_t(1) << (bits - 1)) : 0;
      f.logical_max = bits > 1 ? (int64_t(1) << (bits - 1)) - 1 : 1;
      std::vector<uint8_t> data(16);
      for (auto& b : data) b = uint8_t(rng());
      const std::vector<uint8_t> before = data;
      std::uniform_int_distribution<int64_t> pick(f.logical_min, f.logical_max);
      const int64_t want = pick(rng);
      ASSERT_TRUE(put_field_value(data, f, 1, want));
      int64_t got;
      ASSERT_TRUE(field_value(data, f, 1, &got));
      EXPECT_EQ(got, want) << bits << " bits at " << offset;
      // Neighbouring elements untouched.
      int64_t a0, b0;
      field_value(before, f, 0, &a0);
      field_value(data, f, 0, &b0);
      EXPECT_EQ(a0, b0);
    }
  }
}

void expect_error(std::vector<uint8_t> bytes, const std::string& fragment) {
  try {
    parse_report_descriptor(bytes, "test.bin");
    FAIL() << "accepted a descriptor that should fail with: " << fragment;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.bin byte"), std::string::npos) << e.what();
  }
}

TEST(ReportDescriptor, MalformedDescriptorsAreRefusedWithTheByteOffset) {
  expect_error({0x05}, "needs 1 data bytes");
  expect_error({0x75, 0x00, 0x95, 0x01, 0x81, 0x02}, "Report Size 0");
  expect_error({0x75, 0x21}, "Report Size 33");
  expect_error({0xB4}, "Pop without Push");
  expect_error({0xC0}, "End Collection without");
  expect_error({0xA1, 0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02}, "not closed");
  expect_error({0x95, 0x01, 0x81, 0x02}, "before any Report Size");
  expect_error({0x85, 0x00}, "Report ID 0");
  expect_error({0x75, 0x20, 0x96, 0x00, 0x04, 0x81, 0x02, 0x81, 0x02}, "exceeds 4096 bytes");
  expect_error({0x19, 0x01, 0x75, 0x01, 0x95, 0x01, 0x81, 0x02}, "Usage Minimum without");
  expect_error({0x15, 0x05, 0x25, 0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02},
               "below Logical Minimum");
  expect_error({0x05, 0x01}, "no Input, Output or Feature");
  expect_error({0xFE, 0x05, 0x00}, "long item");
  std::vector<uint8_t> deep;
  for (int k = 0; k < 40; ++k) deep.insert(deep.end(), {0xA1, 0x00});
  expect_error(deep, "deeper than 32");
}

}  // namespace
}  // namespace vista::hid
