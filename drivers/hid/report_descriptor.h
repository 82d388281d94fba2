// HID report descriptors (HID 1.11, section 6.2.2) parsed into the fields of each report,
// and the pure, allocation-free extraction of a field's values from report bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vista::hid {

enum class ReportKind : uint8_t { input, output, feature };

// An extended usage: usage page in the high 16 bits, usage ID in the low 16 bits.
constexpr uint32_t usage(uint16_t page, uint16_t id) {
  return uint32_t(page) << 16 | id;
}
constexpr uint16_t usage_page_of(uint32_t u) {
  return uint16_t(u >> 16);
}
constexpr uint16_t usage_id_of(uint32_t u) {
  return uint16_t(u & 0xFFFF);
}

namespace page {
constexpr uint16_t generic_desktop = 0x01, simulation = 0x02, button = 0x09, ordinal = 0x0A,
                   vendor_first = 0xFF00;
}
namespace desktop {  // Generic Desktop usage IDs (HID Usage Tables, section 4)
constexpr uint16_t pointer = 0x01, mouse = 0x02, joystick = 0x04, gamepad = 0x05, multi_axis = 0x08,
                   x = 0x30, y = 0x31, z = 0x32, rx = 0x33, ry = 0x34, rz = 0x35, slider = 0x36,
                   dial = 0x37, wheel = 0x38, hat_switch = 0x39;
}

// Input/Output/Feature item data bits (HID 1.11, 6.2.2.5).
namespace flag {
constexpr uint16_t constant = 1 << 0, variable = 1 << 1, relative = 1 << 2, wrap = 1 << 3,
                   nonlinear = 1 << 4, no_preferred = 1 << 5, null_state = 1 << 6,
                   is_volatile = 1 << 7, buffered_bytes = 1 << 8;
}

// One Input, Output or Feature main item: `count` elements of `bit_size` bits each.
struct ReportField {
  ReportKind kind = ReportKind::input;
  uint8_t report_id = 0;    // 0 when the descriptor declares no report IDs
  uint32_t bit_offset = 0;  // from the start of the report's data (after the ID byte)
  uint16_t bit_size = 0;
  uint16_t count = 0;
  uint16_t flags = 0;
  // Variable fields: element i has usages[min(i, size-1)] (the HID rule: the last usage repeats).
  // Array fields: an element's value v selects usages[v - logical_min].
  // A Usage Minimum/Maximum pair is kept as a range rather than expanded.
  std::vector<uint32_t> usages;
  uint32_t usage_min = 0, usage_max = 0;
  bool usage_range = false;
  int64_t logical_min = 0, logical_max = 0;
  int64_t physical_min = 0, physical_max = 0;  // equal to the logical range when undeclared
  uint32_t unit = 0;
  int8_t unit_exponent = 0;
  uint32_t application = 0;  // usage of the enclosing Application collection
  uint32_t collection = 0;   // usage of the innermost enclosing collection

  bool is_constant() const { return flags & flag::constant; }
  bool is_variable() const { return flags & flag::variable; }
  bool is_relative() const { return flags & flag::relative; }
  bool is_signed() const { return logical_min < 0; }
  // The usage of element i of a variable field, or of the array value v; 0 when none.
  uint32_t usage_of_element(int i) const;
  uint32_t usage_of_array_value(int64_t v) const;
  // The smallest array value whose usage is u (the inverse of usage_of_array_value), found
  // without walking the logical range, which a device may declare as wide as 2^32.
  bool array_value_of_usage(uint32_t u, int64_t* v) const;
  // Whether element values of this field can carry `u` (range or list).
  bool has_usage(uint32_t u) const;
};

struct ReportDescriptor {
  std::vector<ReportField> fields;
  bool uses_report_ids = false;
  uint32_t top_application = 0;  // usage of the first Application collection

  // Size in bytes of a report's data, without its ID byte; 0 when no such report exists.
  size_t report_bytes(ReportKind kind, uint8_t report_id) const;
  // The largest report of the kind, with its ID byte when IDs are used.
  size_t max_report_length(ReportKind kind) const;
};

// Throws InputError naming the byte offset in the descriptor and the problem. Limits keep a
// hostile descriptor from asking for unbounded memory: at most 32-bit elements, 4096 bytes per
// report, 1024 fields, 32 nested collections and push levels.
ReportDescriptor parse_report_descriptor(std::span<const uint8_t> bytes,
                                         const std::string& where = "report descriptor");

// A received report split into its ID and data. Fails (ok=false) on an empty report.
struct ReportView {
  bool ok = false;
  uint8_t report_id = 0;
  std::span<const uint8_t> data;
};
ReportView split_report(std::span<const uint8_t> report, bool uses_report_ids);

// Element `index` of `field` from the report's data: sign-extended when the logical minimum
// is negative. Returns false (value untouched) when the data are too short for the field.
bool field_value(std::span<const uint8_t> data, const ReportField& field, int index,
                 int64_t* value);
// Writes element `index` (the inverse of field_value, for fakes and tests); false if too short.
bool put_field_value(std::span<uint8_t> data, const ReportField& field, int index, int64_t value);

}  // namespace vista::hid
