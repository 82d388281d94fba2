// Kernel uevent parsing.
#include "drivers/usb/uevent.h"

namespace vista::usb {
namespace {

// Hex (PRODUCT) or decimal (BUSNUM) digits; 0 on anything else or overflow.
uint32_t parse_number(std::string_view s, int base) {
  uint32_t v = 0;
  if (s.empty() || s.size() > 8) return 0;
  for (char c : s) {
    int d = c >= '0' && c <= '9' ? c - '0' : base == 16 && c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (d < 0) return 0;
    v = v * uint32_t(base) + uint32_t(d);
  }
  return v;
}

UeventAction action_of(std::string_view a) {
  if (a == "add") return UeventAction::add;
  if (a == "remove") return UeventAction::remove;
  if (a == "bind") return UeventAction::bind;
  if (a == "unbind") return UeventAction::unbind;
  return UeventAction::other;
}

}  // namespace

bool parse_uevent(std::span<const char> message, Uevent* out) {
  const std::string_view all(message.data(), message.size());
  const size_t first_end = all.find('\0');
  const std::string_view header = all.substr(0, first_end);
  const size_t at = header.find('@');
  if (at == std::string_view::npos || at == 0) return false;  // "libudev" or garbage
  Uevent e;
  e.action = action_of(header.substr(0, at));
  e.devpath = header.substr(at + 1);
  size_t pos = first_end == std::string_view::npos ? all.size() : first_end + 1;
  while (pos < all.size()) {
    size_t end = all.find('\0', pos);
    if (end == std::string_view::npos) end = all.size();
    const std::string_view kv = all.substr(pos, end - pos);
    pos = end + 1;
    const size_t eq = kv.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view key = kv.substr(0, eq), value = kv.substr(eq + 1);
    if (key == "ACTION")
      e.action = action_of(value);
    else if (key == "DEVPATH")
      e.devpath = value;
    else if (key == "SUBSYSTEM")
      e.subsystem = value;
    else if (key == "DEVTYPE")
      e.devtype = value;
    else if (key == "DEVNAME")
      e.devname = value;
    else if (key == "BUSNUM")
      e.busnum = int(parse_number(value, 10));
    else if (key == "DEVNUM")
      e.devnum = int(parse_number(value, 10));
    else if (key == "PRODUCT") {  // "46d/c215/110": vendor/product/bcdDevice, hex without zeros
      const size_t s1 = value.find('/');
      const size_t s2 = s1 == std::string_view::npos ? s1 : value.find('/', s1 + 1);
      if (s1 != std::string_view::npos) {
        e.vendor_id = uint16_t(parse_number(value.substr(0, s1), 16));
        e.product_id = uint16_t(parse_number(value.substr(s1 + 1, s2 - s1 - 1), 16));
      }
    }
  }
  *out = e;
  return true;
}

}  // namespace vista::usb
