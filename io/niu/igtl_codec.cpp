// OpenIGTLink header, extended header and IMAGE header coding, big-endian, with CRC-64.
#include "io/niu/igtl_codec.h"

#include <algorithm>
#include <cstring>

#include "io/niu/big_endian.h"

namespace vista::igtl {
namespace {

// CRC-64/ECMA-182, MSB-first table computed once at compile time.
constexpr std::array<uint64_t, 256> make_table() {
  std::array<uint64_t, 256> t{};
  for (uint64_t i = 0; i < 256; ++i) {
    uint64_t c = i << 56;
    for (int b = 0; b < 8; ++b)
      c = (c & (uint64_t(1) << 63)) ? (c << 1) ^ 0x42F0E1EBA9EA3693ull : c << 1;
    t[size_t(i)] = c;
  }
  return t;
}
constexpr std::array<uint64_t, 256> kTable = make_table();

std::string_view text(const char* p, size_t n) {
  return {p, size_t(std::find(p, p + n, '\0') - p)};
}

}  // namespace

uint64_t crc64(std::span<const uint8_t> bytes, uint64_t crc) {
  for (uint8_t b : bytes) crc = kTable[size_t((crc >> 56) ^ b)] ^ (crc << 8);
  return crc;
}

std::string_view Header::type_name() const {
  return text(type.data(), type.size());
}
std::string_view Header::device() const {
  return text(device_name.data(), device_name.size());
}

const char* describe(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::truncated:
      return "message truncated";
    case Status::bad_version:
      return "header version is neither 1 nor 2";
    case Status::body_too_large:
      return "body larger than the link accepts";
    case Status::crc_mismatch:
      return "body CRC-64 does not match the header";
    case Status::bad_extended_header:
      return "extended header inconsistent with the body";
    case Status::bad_image_header:
      return "IMAGE header invalid (type, sizes or sub-volume)";
    case Status::bad_content:
      return "message content breaks its layout or value ranges";
    case Status::too_large_for_link:
      return "message larger than this link's receive buffer";
  }
  return "unknown status";
}

void encode_header(const Header& h, std::span<uint8_t, kHeaderSize> o) {
  put_be<uint16_t>(o.data(), h.version);
  std::memcpy(o.data() + 2, h.type.data(), 12);
  std::memcpy(o.data() + 14, h.device_name.data(), 20);
  put_be<uint64_t>(o.data() + 34, h.timestamp);
  put_be<uint64_t>(o.data() + 42, h.body_size);
  put_be<uint64_t>(o.data() + 50, h.crc);
}

Status decode_header(std::span<const uint8_t> in, Header* h) {
  if (in.size() < kHeaderSize) return Status::truncated;
  h->version = get_be<uint16_t>(in.data());
  std::memcpy(h->type.data(), in.data() + 2, 12);
  std::memcpy(h->device_name.data(), in.data() + 14, 20);
  h->timestamp = get_be<uint64_t>(in.data() + 34);
  h->body_size = get_be<uint64_t>(in.data() + 42);
  h->crc = get_be<uint64_t>(in.data() + 50);
  if (h->version != 1 && h->version != 2) return Status::bad_version;
  if (h->body_size > kMaxBodySize) return Status::body_too_large;
  return Status::ok;
}

Status check_body(const Header& h, std::span<const uint8_t> body) {
  if (body.size() < h.body_size) return Status::truncated;
  return crc64(body.first(size_t(h.body_size))) == h.crc ? Status::ok : Status::crc_mismatch;
}

void encode_extended(const ExtendedHeader& e, std::span<uint8_t, kExtendedHeaderSize> o) {
  put_be<uint16_t>(o.data(), e.size);
  put_be<uint16_t>(o.data() + 2, e.metadata_header_size);
  put_be<uint32_t>(o.data() + 4, e.metadata_size);
  put_be<uint32_t>(o.data() + 8, e.message_id);
}

Status decode_extended(std::span<const uint8_t> body, ExtendedHeader* e) {
  if (body.size() < kExtendedHeaderSize) return Status::truncated;
  e->size = get_be<uint16_t>(body.data());
  e->metadata_header_size = get_be<uint16_t>(body.data() + 2);
  e->metadata_size = get_be<uint32_t>(body.data() + 4);
  e->message_id = get_be<uint32_t>(body.data() + 8);
  if (e->size < kExtendedHeaderSize ||
      uint64_t(e->size) + e->metadata_header_size + e->metadata_size > body.size())
    return Status::bad_extended_header;
  return Status::ok;
}

size_t ImageHeader::scalar_bytes() const {
  switch (scalar_type) {
    case 2:
    case 3:
      return 1;
    case 4:
    case 5:
      return 2;
    case 6:
    case 7:
    case 10:
      return 4;
    case 11:
      return 8;
    default:
      return 0;
  }
}

uint64_t ImageHeader::data_bytes() const {
  return uint64_t(subvolume_size[0]) * subvolume_size[1] * subvolume_size[2] * components *
         scalar_bytes();
}

void encode_image_header(const ImageHeader& h, std::span<uint8_t, kImageHeaderSize> o) {
  uint8_t* p = o.data();
  put_be<uint16_t>(p, h.version);
  p[2] = h.components, p[3] = h.scalar_type, p[4] = h.endian, p[5] = h.coordinate;
  for (int a = 0; a < 3; ++a) put_be<uint16_t>(p + 6 + 2 * a, h.size[size_t(a)]);
  for (int k = 0; k < 12; ++k) put_be_float(p + 12 + 4 * k, h.matrix[size_t(k)]);
  for (int a = 0; a < 3; ++a) put_be<uint16_t>(p + 60 + 2 * a, h.subvolume_offset[size_t(a)]);
  for (int a = 0; a < 3; ++a) put_be<uint16_t>(p + 66 + 2 * a, h.subvolume_size[size_t(a)]);
}

Status decode_image_header(std::span<const uint8_t> in, ImageHeader* h) {
  if (in.size() < kImageHeaderSize) return Status::truncated;
  const uint8_t* p = in.data();
  h->version = get_be<uint16_t>(p);
  h->components = p[2], h->scalar_type = p[3], h->endian = p[4], h->coordinate = p[5];
  for (int a = 0; a < 3; ++a) h->size[size_t(a)] = get_be<uint16_t>(p + 6 + 2 * a);
  for (int k = 0; k < 12; ++k) h->matrix[size_t(k)] = get_be_float(p + 12 + 4 * k);
  for (int a = 0; a < 3; ++a) h->subvolume_offset[size_t(a)] = get_be<uint16_t>(p + 60 + 2 * a);
  for (int a = 0; a < 3; ++a) h->subvolume_size[size_t(a)] = get_be<uint16_t>(p + 66 + 2 * a);
  if (h->scalar_bytes() == 0 || h->components == 0 || (h->endian != 1 && h->endian != 2) ||
      (h->coordinate != 1 && h->coordinate != 2))
    return Status::bad_image_header;
  for (int a = 0; a < 3; ++a) {
    const size_t i = size_t(a);
    if (h->size[i] == 0 || h->subvolume_size[i] == 0 ||
        uint32_t(h->subvolume_offset[i]) + h->subvolume_size[i] > h->size[i])
      return Status::bad_image_header;
  }
  return Status::ok;
}

}  // namespace vista::igtl
