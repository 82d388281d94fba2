// hid-recorder text format: parser and writer.
#include "io/hid_recording.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/text_fields.h"

namespace vista {
namespace {

constexpr size_t kMaxReport = 4096;  // hidraw's HID_MAX_BUFFER_SIZE
constexpr size_t kMaxDescriptor = 4096;

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

uint64_t parse_unsigned(std::string_view t, int base, uint64_t max, const std::string& where,
                        const char* what) {
  if (t.empty() || t.size() > 20)
    throw InputError(where, std::string("bad ") + what + " '" + std::string(t) + "'");
  uint64_t v = 0;
  for (char c : t) {
    int d = c >= '0' && c <= '9'   ? c - '0'
            : c >= 'a' && c <= 'f' ? c - 'a' + 10
            : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                   : 99;
    if (d >= base || v > (max - uint64_t(d)) / uint64_t(base)) {
      throw InputError(where, std::string("bad ") + what + " '" + std::string(t) + "'");
    }
    v = v * uint64_t(base) + uint64_t(d);
  }
  return v;
}

// "size b0 b1 ..." with the size checked against the bytes.
std::vector<uint8_t> parse_bytes(const std::vector<std::string_view>& tok, size_t first,
                                 size_t limit, const std::string& where) {
  if (tok.size() <= first) throw InputError(where, "missing byte count");
  const uint64_t n = parse_unsigned(tok[first], 10, limit, where, "byte count");
  if (tok.size() - first - 1 != n) {
    throw InputError(where, "byte count " + std::to_string(n) + " but " +
                                std::to_string(tok.size() - first - 1) + " bytes given");
  }
  std::vector<uint8_t> out;
  out.reserve(n);
  for (size_t k = first + 1; k < tok.size(); ++k) {
    if (tok[k].size() != 2) throw InputError(where, "bad byte '" + std::string(tok[k]) + "'");
    out.push_back(uint8_t(parse_unsigned(tok[k], 16, 255, where, "byte")));
  }
  return out;
}

// "seconds.microseconds" as nanoseconds.
int64_t parse_timestamp(std::string_view t, const std::string& where) {
  const size_t dot = t.find('.');
  if (dot == std::string_view::npos || dot == 0 || t.size() - dot - 1 != 6) {
    throw InputError(where,
                     "bad timestamp '" + std::string(t) + "' (expected seconds.microseconds)");
  }
  const uint64_t s = parse_unsigned(t.substr(0, dot), 10, 1'000'000'000, where, "timestamp");
  const uint64_t us = parse_unsigned(t.substr(dot + 1), 10, 999'999, where, "timestamp");
  return int64_t(s) * 1'000'000'000 + int64_t(us) * 1000;
}

}  // namespace

HidRecording parse_hid_recording(std::string_view text, const std::string& where) {
  HidRecording r;
  int device = 0;
  std::vector<int64_t> last_t;
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string at = where + ":" + std::to_string(line_no);
    const auto tok = split(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string_view key = tok[0];
    if (key.size() != 2 || key[1] != ':')
      throw InputError(at, "unknown line '" + std::string(line.substr(0, 40)) + "'");
    auto current = [&]() -> HidRecordedDevice& {
      while (int(r.devices.size()) <= device) r.devices.emplace_back(), last_t.push_back(0);
      return r.devices[size_t(device)];
    };
    switch (key[0]) {
      case 'D':
        if (tok.size() != 2) throw InputError(at, "D: takes one device index");
        device = int(parse_unsigned(tok[1], 10, 63, at, "device index"));
        break;
      case 'R':
        current().descriptor = parse_bytes(tok, 1, kMaxDescriptor, at);
        break;
      case 'N':
        current().name = trim(line.substr(2));
        break;
      case 'P':
        current().phys = trim(line.substr(2));
        break;
      case 'I':
        if (tok.size() != 4) throw InputError(at, "I: takes bus, vendor and product (hex)");
        current().bus = uint32_t(parse_unsigned(tok[1], 16, 0xFFFF, at, "bus"));
        current().vendor_id = uint16_t(parse_unsigned(tok[2], 16, 0xFFFF, at, "vendor id"));
        current().product_id = uint16_t(parse_unsigned(tok[3], 16, 0xFFFF, at, "product id"));
        break;
      case 'E': {
        if (current().descriptor.empty()) throw InputError(at, "event before the device's R: line");
        if (tok.size() < 2) throw InputError(at, "E: needs a timestamp");
        HidRecordedEvent e;
        e.device = device;
        e.t_ns = parse_timestamp(tok[1], at);
        if (e.t_ns < last_t[size_t(device)]) throw InputError(at, "timestamp goes backwards");
        last_t[size_t(device)] = e.t_ns;
        e.report = parse_bytes(tok, 2, kMaxReport, at);
        if (e.report.empty()) throw InputError(at, "empty report");
        r.events.push_back(std::move(e));
        break;
      }
      default:
        throw InputError(at, "unknown line type '" + std::string(key) + "'");
    }
  }
  if (r.devices.empty()) throw InputError(where, "no device (R: line) in the recording");
  for (size_t d = 0; d < r.devices.size(); ++d) {
    if (r.devices[d].descriptor.empty())
      throw InputError(where, "device " + std::to_string(d) + " has no R: line");
  }
  // Devices recorded together are interleaved by time for replay.
  std::stable_sort(
      r.events.begin(), r.events.end(),
      [](const HidRecordedEvent& a, const HidRecordedEvent& b) { return a.t_ns < b.t_ns; });
  return r;
}

HidRecording read_hid_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the HID recording");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_hid_recording(ss.str(), path);
}

std::string format_hid_recording(const HidRecording& r) {
  std::string out;
  char buf[64];
  auto bytes = [&](const std::vector<uint8_t>& b) {
    out += std::to_string(b.size());
    for (uint8_t x : b) {
      std::snprintf(buf, sizeof buf, " %02x", x);
      out += buf;
    }
    out += '\n';
  };
  const bool several = r.devices.size() > 1;
  for (size_t d = 0; d < r.devices.size(); ++d) {
    const HidRecordedDevice& dev = r.devices[d];
    if (several) out += "D: " + std::to_string(d) + "\n";
    out += "# " + dev.name + "\n";
    out += "R: ";
    bytes(dev.descriptor);
    out += "N: " + dev.name + "\n";
    out += "P: " + dev.phys + "\n";
    std::snprintf(buf, sizeof buf, "I: %x %04x %04x\n", dev.bus, dev.vendor_id, dev.product_id);
    out += buf;
  }
  int current = several ? int(r.devices.size()) - 1 : 0;
  for (const HidRecordedEvent& e : r.events) {
    if (several && e.device != current) {
      out += "D: " + std::to_string(e.device) + "\n";
      current = e.device;
    }
    std::snprintf(buf, sizeof buf, "E: %06" PRId64 ".%06" PRId64 " ", e.t_ns / 1'000'000'000,
                  (e.t_ns % 1'000'000'000) / 1000);
    out += buf;
    bytes(e.report);
  }
  return out;
}

void write_hid_recording(const std::string& path, const HidRecording& r) {
  std::ofstream out(path, std::ios::binary);
  out << format_hid_recording(r);
  if (!out) throw InputError(path, "cannot write the HID recording");
}

}  // namespace vista
