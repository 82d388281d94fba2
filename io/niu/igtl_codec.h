// OpenIGTLink framing for the NIU dose link: the 58-byte big-endian header with its CRC-64,
// the version 2 extended header, and the IMAGE body header. Pure, allocation-free functions
// over byte spans, so the real-time side can decode in place and the fuzzer can reach them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace vista::igtl {

inline constexpr size_t kHeaderSize = 58;
inline constexpr size_t kExtendedHeaderSize = 12;  // version 2
inline constexpr size_t kImageHeaderSize = 72;
inline constexpr uint64_t kMaxBodySize = uint64_t(256) << 20;  // larger bodies are refused

// CRC-64 as OpenIGTLink computes it (ECMA-182 polynomial 0x42F0E1EBA9EA3693, MSB first,
// initial value 0, no final xor).
uint64_t crc64(std::span<const uint8_t> bytes, uint64_t crc = 0);

struct Header {
  uint16_t version = 2;
  std::array<char, 12> type{};         // NUL-padded, e.g. "IMAGE"
  std::array<char, 20> device_name{};  // NUL-padded
  uint64_t timestamp = 0;              // seconds in the upper 32 bits, fraction in the lower
  uint64_t body_size = 0;
  uint64_t crc = 0;  // of the body

  std::string_view type_name() const;
  std::string_view device() const;
};

enum class Status {
  ok,
  truncated,       // fewer bytes than the header or body needs
  bad_version,     // neither 1 nor 2
  body_too_large,  // over kMaxBodySize
  crc_mismatch,    // the body's CRC differs from the header's
  bad_extended_header,
  bad_image_header,
  bad_content,         // a STATUS or VISTA_BEAM body that breaks its layout or ranges
  too_large_for_link,  // fits the protocol but not the receiver's fixed buffer
};
const char* describe(Status s);

// Sets the fixed-width text fields (truncating to fit) and encodes 58 bytes.
template <size_t N>
void set_text(std::array<char, N>& field, std::string_view text) {
  field.fill('\0');
  for (size_t k = 0; k < N && k < text.size(); ++k) field[k] = text[k];
}
void encode_header(const Header& h, std::span<uint8_t, kHeaderSize> out);
Status decode_header(std::span<const uint8_t> in, Header* h);
// Checks the body against the header's size and CRC.
Status check_body(const Header& h, std::span<const uint8_t> body);

struct ExtendedHeader {
  uint16_t size = kExtendedHeaderSize;
  uint16_t metadata_header_size = 0;
  uint32_t metadata_size = 0;
  uint32_t message_id = 0;  // Vista: the plan revision for dose slices
};
void encode_extended(const ExtendedHeader& e, std::span<uint8_t, kExtendedHeaderSize> out);
Status decode_extended(std::span<const uint8_t> body, ExtendedHeader* e);

// The IMAGE message's own header: a sub-volume of a larger grid.
struct ImageHeader {
  uint16_t version = 1;
  uint8_t components = 1;
  uint8_t scalar_type = 10;  // 2 int8, 3 uint8, 4 int16, 5 uint16, 6 int32, 7 uint32, 10 float32
  uint8_t endian = 1;        // 1 big, 2 little
  uint8_t coordinate = 2;    // 1 RAS, 2 LPS
  std::array<uint16_t, 3> size{};  // the whole grid
  std::array<float, 12> matrix{};  // tx ty tz, sx sy sz, nx ny nz (scaled by spacing), centre
  std::array<uint16_t, 3> subvolume_offset{}, subvolume_size{};

  size_t scalar_bytes() const;  // 0 for an unknown type
  uint64_t data_bytes() const;  // of the sub-volume
};
void encode_image_header(const ImageHeader& h, std::span<uint8_t, kImageHeaderSize> out);
// Refuses unknown scalar types, empty or out-of-grid sub-volumes.
Status decode_image_header(std::span<const uint8_t> in, ImageHeader* h);

}  // namespace vista::igtl
