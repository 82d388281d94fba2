// HID report descriptor parsing: the item state machine of HID 1.11 section 6.2.2.
#include "drivers/hid/report_descriptor.h"

#include <algorithm>
#include <array>
#include <map>

#include "core/error.h"

namespace vista::hid {
namespace {

constexpr int kMaxElementBits = 32;
constexpr uint32_t kMaxReportBits = 4096 * 8;
constexpr size_t kMaxFields = 1024;
constexpr size_t kMaxUsages = 1024;
constexpr int kMaxDepth = 32;

enum ItemType : uint8_t { kMain = 0, kGlobal = 1, kLocal = 2 };

// Global items hold their raw data; signedness of logical/physical maximum depends on the
// minimum and is decided at the main item, as Linux's hid-core does.
struct GlobalState {
  uint16_t usage_page = 0;
  uint32_t logical_min = 0, logical_max = 0, physical_min = 0, physical_max = 0;
  int logical_min_size = 0, logical_max_size = 0, physical_min_size = 0, physical_max_size = 0;
  int8_t unit_exponent = 0;
  uint32_t unit = 0;
  uint32_t report_size = 0, report_count = 0;
  uint8_t report_id = 0;
};

// A Usage as written: the page is filled in at the main item unless the item gave it.
struct LocalUsage {
  uint32_t value;
  bool extended;
};

struct LocalState {
  std::vector<LocalUsage> usages;
  LocalUsage usage_min{0, false}, usage_max{0, false};
  bool has_min = false, has_max = false;
  int delimiter_depth = 0;
  void clear() { *this = LocalState{}; }
};

int64_t as_signed(uint32_t raw, int size) {
  switch (size) {
    case 1:
      return int8_t(raw);
    case 2:
      return int16_t(raw);
    case 4:
      return int32_t(raw);
    default:
      return 0;
  }
}

uint32_t complete(LocalUsage u, uint16_t page) {
  return u.extended ? u.value : (uint32_t(page) << 16 | (u.value & 0xFFFF));
}

class Parser {
 public:
  Parser(std::span<const uint8_t> bytes, const std::string& where) : bytes_(bytes), where_(where) {}

  ReportDescriptor parse() {
    size_t pos = 0;
    while (pos < bytes_.size()) {
      offset_ = pos;
      const uint8_t prefix = bytes_[pos];
      if (prefix == 0xFE) {  // long item: bDataSize, bLongItemTag, data; no tags are defined
        if (pos + 2 >= bytes_.size()) fail("long item runs past the end of the descriptor");
        const size_t size = bytes_[pos + 1];
        if (pos + 3 + size > bytes_.size()) fail("long item runs past the end of the descriptor");
        pos += 3 + size;
        continue;
      }
      const int size = (prefix & 3) == 3 ? 4 : (prefix & 3);
      const auto type = ItemType((prefix >> 2) & 3);
      const uint8_t tag = prefix >> 4;
      if (pos + 1 + size > bytes_.size()) {
        fail("item 0x" + hex(prefix) + " needs " + std::to_string(size) +
             " data bytes but the descriptor ends");
      }
      uint32_t data = 0;
      for (int k = 0; k < size; ++k) data |= uint32_t(bytes_[pos + 1 + k]) << (8 * k);
      pos += 1 + size;
      switch (type) {
        case kMain:
          main_item(tag, data);
          break;
        case kGlobal:
          global_item(tag, data, size);
          break;
        case kLocal:
          local_item(tag, data, size);
          break;
        default:
          fail("reserved item type in 0x" + hex(prefix));
      }
    }
    offset_ = bytes_.size();
    if (!collections_.empty()) fail("collection not closed at the end of the descriptor");
    if (result_.fields.empty()) fail("no Input, Output or Feature items");
    return std::move(result_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(where_ + " byte " + std::to_string(offset_), what);
  }
  static std::string hex(uint8_t b) {
    static const char* d = "0123456789abcdef";
    return {d[b >> 4], d[b & 15]};
  }

  void global_item(uint8_t tag, uint32_t data, int size) {
    switch (tag) {
      case 0x0:
        g_.usage_page = uint16_t(data);
        break;
      case 0x1:
        g_.logical_min = data, g_.logical_min_size = size;
        break;
      case 0x2:
        g_.logical_max = data, g_.logical_max_size = size;
        break;
      case 0x3:
        g_.physical_min = data, g_.physical_min_size = size;
        break;
      case 0x4:
        g_.physical_max = data, g_.physical_max_size = size;
        break;
      case 0x5:
        g_.unit_exponent = int8_t(int(data & 0xF) >= 8 ? int(data & 0xF) - 16 : int(data & 0xF));
        break;
      case 0x6:
        g_.unit = data;
        break;
      case 0x7:
        if (data == 0 || data > kMaxElementBits) {
          fail("Report Size " + std::to_string(data) + " outside 1.." +
               std::to_string(kMaxElementBits) + " bits");
        }
        g_.report_size = data;
        break;
      case 0x8:
        if (data == 0 || data > 255) fail("Report ID " + std::to_string(data) + " outside 1..255");
        g_.report_id = uint8_t(data);
        result_.uses_report_ids = true;
        break;
      case 0x9:
        if (data > kMaxReportBits) fail("Report Count " + std::to_string(data) + " too large");
        g_.report_count = data;
        break;
      case 0xA:
        if (stack_.size() >= kMaxDepth) fail("Push nested deeper than 32");
        stack_.push_back(g_);
        break;
      case 0xB:
        if (stack_.empty()) fail("Pop without Push");
        g_ = stack_.back();
        stack_.pop_back();
        break;
      default:
        fail("reserved global item tag " + std::to_string(tag));
    }
  }

  void local_item(uint8_t tag, uint32_t data, int size) {
    const LocalUsage u{data, size == 4};
    switch (tag) {
      case 0x0:
        if (l_.usages.size() >= kMaxUsages) fail("more than 1024 usages before one main item");
        l_.usages.push_back(u);
        break;
      case 0x1:
        l_.usage_min = u, l_.has_min = true;
        break;
      case 0x2:
        l_.usage_max = u, l_.has_max = true;
        break;
      case 0xA:  // delimiter: alternative usage sets; only the first set is kept
        if (data == 1)
          ++l_.delimiter_depth;
        else if (data == 0 && l_.delimiter_depth > 0)
          --l_.delimiter_depth;
        else
          fail("unbalanced Delimiter");
        break;
      default:
        break;  // designators and strings carry nothing this parser uses
    }
  }

  void main_item(uint8_t tag, uint32_t data) {
    switch (tag) {
      case 0x8:
        add_field(ReportKind::input, data);
        break;
      case 0x9:
        add_field(ReportKind::output, data);
        break;
      case 0xB:
        add_field(ReportKind::feature, data);
        break;
      case 0xA: {  // Collection
        if (collections_.size() >= kMaxDepth) fail("collections nested deeper than 32");
        const uint32_t u = l_.usages.empty() ? 0 : complete(l_.usages.front(), g_.usage_page);
        collections_.push_back({uint8_t(data), u});
        if (data == 1 && result_.top_application == 0) result_.top_application = u;
        break;
      }
      case 0xC:
        if (collections_.empty()) fail("End Collection without a Collection");
        collections_.pop_back();
        break;
      default:
        fail("reserved main item tag " + std::to_string(tag));
    }
    l_.clear();
  }

  void add_field(ReportKind kind, uint32_t data) {
    if (g_.report_size == 0) fail("main item before any Report Size");
    if (result_.fields.size() >= kMaxFields) fail("more than 1024 fields");
    ReportField f;
    f.kind = kind;
    f.report_id = g_.report_id;
    f.bit_size = uint16_t(g_.report_size);
    f.count = uint16_t(g_.report_count);
    f.flags = uint16_t(data & 0x1FF);
    uint32_t& cursor = cursors_[key(kind, g_.report_id)];
    f.bit_offset = cursor;
    const uint64_t end = uint64_t(cursor) + uint64_t(f.bit_size) * f.count;
    if (end > kMaxReportBits)
      fail("report " + std::to_string(g_.report_id) + " exceeds 4096 bytes");
    cursor = uint32_t(end);
    if (f.count == 0) {  // legal but carries nothing
      return;
    }
    for (const LocalUsage& u : l_.usages) f.usages.push_back(complete(u, g_.usage_page));
    if (l_.has_min != l_.has_max) fail("Usage Minimum without Usage Maximum");
    if (l_.has_min) {
      f.usage_range = true;
      f.usage_min = complete(l_.usage_min, g_.usage_page);
      f.usage_max = complete(l_.usage_max, g_.usage_page);
      if (f.usage_max < f.usage_min) fail("Usage Maximum below Usage Minimum");
    }
    f.logical_min = as_signed(g_.logical_min, g_.logical_min_size);
    f.logical_max = f.logical_min < 0 ? as_signed(g_.logical_max, g_.logical_max_size)
                                      : int64_t(g_.logical_max);
    if (!f.is_constant() && f.logical_max < f.logical_min) {
      fail("Logical Maximum " + std::to_string(f.logical_max) + " below Logical Minimum " +
           std::to_string(f.logical_min));
    }
    f.physical_min = as_signed(g_.physical_min, g_.physical_min_size);
    f.physical_max = f.physical_min < 0 ? as_signed(g_.physical_max, g_.physical_max_size)
                                        : int64_t(g_.physical_max);
    if (f.physical_min == 0 && f.physical_max == 0) {
      f.physical_min = f.logical_min;
      f.physical_max = f.logical_max;
    }
    f.unit = g_.unit;
    f.unit_exponent = g_.unit_exponent;
    for (const auto& c : collections_) {
      if (c.type == 1) {
        f.application = c.usage;
        break;
      }
    }
    if (!collections_.empty()) f.collection = collections_.back().usage;
    result_.fields.push_back(std::move(f));
  }

  static int key(ReportKind kind, uint8_t id) { return int(kind) << 8 | id; }

  struct Collection {
    uint8_t type;
    uint32_t usage;
  };

  std::span<const uint8_t> bytes_;
  const std::string& where_;
  size_t offset_ = 0;
  GlobalState g_;
  LocalState l_;
  std::vector<GlobalState> stack_;
  std::vector<Collection> collections_;
  std::map<int, uint32_t> cursors_;
  ReportDescriptor result_;
};

}  // namespace

uint32_t ReportField::usage_of_element(int i) const {
  if (usage_range) {
    const uint64_t u = uint64_t(usage_min) + uint64_t(std::max(i, 0));
    return u <= usage_max ? uint32_t(u) : usage_max;
  }
  if (usages.empty()) return 0;
  return usages[std::min<size_t>(size_t(std::max(i, 0)), usages.size() - 1)];
}

uint32_t ReportField::usage_of_array_value(int64_t v) const {
  if (v < logical_min || v > logical_max) return 0;  // out of range: nothing pressed
  const int64_t k = v - logical_min;
  if (usage_range) {
    const int64_t u = int64_t(usage_min) + k;
    return u <= int64_t(usage_max) ? uint32_t(u) : 0;
  }
  return k < int64_t(usages.size()) ? usages[size_t(k)] : 0;
}

bool ReportField::array_value_of_usage(uint32_t u, int64_t* v) const {
  if (u == 0 || logical_max < logical_min) return false;
  int64_t k;
  if (usage_range) {
    if (u < usage_min || u > usage_max) return false;
    k = int64_t(u) - int64_t(usage_min);
  } else {
    const auto it = std::find(usages.begin(), usages.end(), u);
    if (it == usages.end()) return false;
    k = it - usages.begin();
  }
  if (k > logical_max - logical_min) return false;
  *v = logical_min + k;
  return true;
}

bool ReportField::has_usage(uint32_t u) const {
  if (usage_range && u >= usage_min && u <= usage_max) return true;
  return std::find(usages.begin(), usages.end(), u) != usages.end();
}

size_t ReportDescriptor::report_bytes(ReportKind kind, uint8_t report_id) const {
  uint32_t bits = 0;
  bool found = false;
  for (const ReportField& f : fields) {
    if (f.kind != kind || f.report_id != report_id) continue;
    found = true;
    bits = std::max(bits, f.bit_offset + uint32_t(f.bit_size) * f.count);
  }
  return found ? (bits + 7) / 8 : 0;
}

size_t ReportDescriptor::max_report_length(ReportKind kind) const {
  size_t best = 0;
  for (const ReportField& f : fields) {
    if (f.kind == kind) best = std::max(best, report_bytes(kind, f.report_id));
  }
  return best + (uses_report_ids ? 1 : 0);
}

ReportDescriptor parse_report_descriptor(std::span<const uint8_t> bytes, const std::string& where) {
  return Parser(bytes, where).parse();
}

ReportView split_report(std::span<const uint8_t> report, bool uses_report_ids) {
  ReportView v;
  if (report.empty()) return v;
  v.ok = true;
  if (uses_report_ids) {
    v.report_id = report[0];
    v.data = report.subspan(1);
  } else {
    v.data = report;
  }
  return v;
}

bool field_value(std::span<const uint8_t> data, const ReportField& field, int index,
                 int64_t* value) {
  if (index < 0 || index >= field.count) return false;
  const uint32_t first = field.bit_offset + uint32_t(index) * field.bit_size;
  const uint32_t last = first + field.bit_size - 1;
  if (last / 8 >= data.size()) return false;
  uint64_t raw = 0;
  for (uint32_t byte = first / 8; byte <= last / 8; ++byte) {
    raw |= uint64_t(data[byte]) << (8 * (byte - first / 8));
  }
  raw >>= first % 8;
  const uint64_t mask = field.bit_size >= 64 ? ~0ull : ((1ull << field.bit_size) - 1);
  raw &= mask;
  if (field.is_signed() && field.bit_size < 64 && (raw >> (field.bit_size - 1)) & 1) {
    *value = int64_t(raw | ~mask);
  } else {
    *value = int64_t(raw);
  }
  return true;
}

bool put_field_value(std::span<uint8_t> data, const ReportField& field, int index, int64_t value) {
  if (index < 0 || index >= field.count) return false;
  const uint32_t first = field.bit_offset + uint32_t(index) * field.bit_size;
  if ((first + field.bit_size - 1) / 8 >= data.size()) return false;
  for (uint32_t b = 0; b < field.bit_size; ++b) {
    const uint32_t bit = first + b;
    const uint8_t m = uint8_t(1u << (bit % 8));
    if ((uint64_t(value) >> b) & 1)
      data[bit / 8] |= m;
    else
      data[bit / 8] &= uint8_t(~m);
  }
  return true;
}

}  // namespace vista::hid
