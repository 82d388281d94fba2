// OpenIGTLink framing: the CRC-64 check value, the header's byte layout, round trips, and the
// malformed messages the link must refuse.
#include "io/niu/igtl_codec.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace vista::igtl {
namespace {

std::span<const uint8_t> bytes(const char* s) {
  return {reinterpret_cast<const uint8_t*>(s), std::strlen(s)};
}

TEST(IgtlCodec, Crc64MatchesTheEcma182CheckValue) {
  // The catalogued check value of CRC-64/ECMA-182 (width 64, poly 0x42f0e1eba9ea3693, init 0,
  // not reflected, no final xor) over "123456789".
  EXPECT_EQ(crc64(bytes("123456789")), 0x6C40DF5F0B497347ull);
  EXPECT_EQ(crc64({}), 0u);
  // Incremental computation equals one pass.
  EXPECT_EQ(crc64(bytes("56789"), crc64(bytes("1234"))), crc64(bytes("123456789")));
}

TEST(IgtlCodec, HeaderBytesAreBigEndianAtTheirOffsets) {
  Header h;
  h.version = 2;
  set_text(h.type, "IMAGE");
  set_text(h.device_name, "vista-dosed");
  h.timestamp = 0x0102030405060708ull;
  h.body_size = 0x1122;
  h.crc = 0xA1B2C3D4E5F60718ull;
  std::array<uint8_t, kHeaderSize> out{};
  encode_header(h, out);
  EXPECT_EQ(out[0], 0x00);
  EXPECT_EQ(out[1], 0x02);
  EXPECT_EQ(std::memcmp(out.data() + 2, "IMAGE\0\0\0\0\0\0\0", 12), 0);
  EXPECT_EQ(std::memcmp(out.data() + 14, "vista-dosed", 11), 0);
  EXPECT_EQ(out[34], 0x01);
  EXPECT_EQ(out[41], 0x08);
  EXPECT_EQ(out[48], 0x11);
  EXPECT_EQ(out[49], 0x22);
  EXPECT_EQ(out[50], 0xA1);
  EXPECT_EQ(out[57], 0x18);
  Header back;
  ASSERT_EQ(decode_header(out, &back), Status::ok);
  EXPECT_EQ(back.type_name(), "IMAGE");
  EXPECT_EQ(back.device(), "vista-dosed");
  EXPECT_EQ(back.timestamp, h.timestamp);
  EXPECT_EQ(back.body_size, h.body_size);
  EXPECT_EQ(back.crc, h.crc);
  // A 20-character device name fills its field with no terminator and still reads back.
  set_text(h.device_name, "abcdefghijklmnopqrstuvwxyz");
  encode_header(h, out);
  ASSERT_EQ(decode_header(out, &back), Status::ok);
  EXPECT_EQ(back.device(), "abcdefghijklmnopqrst");
}

TEST(IgtlCodec, MalformedMessagesAreRefused) {
  Header h;
  set_text(h.type, "STATUS");
  std::vector<uint8_t> body = {1, 2, 3, 4, 5};
  h.body_size = body.size();
  h.crc = crc64(body);
  std::array<uint8_t, kHeaderSize> out{};
  encode_header(h, out);
  Header back;
  EXPECT_EQ(decode_header(std::span(out).first(57), &back), Status::truncated);
  ASSERT_EQ(decode_header(out, &back), Status::ok);
  EXPECT_EQ(check_body(back, body), Status::ok);
  EXPECT_EQ(check_body(back, std::span(body).first(4)), Status::truncated);
  body[2] ^= 0x10;
  EXPECT_EQ(check_body(back, body), Status::crc_mismatch);
  h.version = 3;
  encode_header(h, out);
  EXPECT_EQ(decode_header(out, &back), Status::bad_version);
  h.version = 1;  // what OpenIGTLink 1.x peers send
  h.body_size = kMaxBodySize + 1;
  encode_header(h, out);
  EXPECT_EQ(decode_header(out, &back), Status::body_too_large);
  EXPECT_STRNE(describe(Status::crc_mismatch), describe(Status::ok));
}

TEST(IgtlCodec, ExtendedHeaderMustFitTheBody) {
  ExtendedHeader e;
  e.message_id = 42;
  e.metadata_size = 8;
  std::array<uint8_t, kExtendedHeaderSize> out{};
  encode_extended(e, out);
  std::vector<uint8_t> body(out.begin(), out.end());
  ExtendedHeader back;
  EXPECT_EQ(decode_extended(body, &back), Status::bad_extended_header);  // metadata missing
  body.resize(body.size() + 8);
  ASSERT_EQ(decode_extended(body, &back), Status::ok);
  EXPECT_EQ(back.message_id, 42u);
  EXPECT_EQ(decode_extended(std::span(body).first(11), &back), Status::truncated);
}

TEST(IgtlCodec, ImageHeaderRoundTripAndSubVolumeChecks) {
  ImageHeader h;
  h.scalar_type = 5;  // uint16
  h.size = {100, 80, 60};
  h.subvolume_offset = {0, 0, 17};
  h.subvolume_size = {100, 80, 1};  // one dose slice
  for (int k = 0; k < 12; ++k) h.matrix[size_t(k)] = 0.5f * float(k) - 1.0f;
  std::array<uint8_t, kImageHeaderSize> out{};
  encode_image_header(h, out);
  ImageHeader back;
  ASSERT_EQ(decode_image_header(out, &back), Status::ok);
  EXPECT_EQ(back.size, h.size);
  EXPECT_EQ(back.subvolume_offset, h.subvolume_offset);
  EXPECT_EQ(back.matrix, h.matrix);
  EXPECT_EQ(back.data_bytes(), uint64_t(100 * 80 * 2));
  h.subvolume_offset[2] = 60;  // beyond the grid
  encode_image_header(h, out);
  EXPECT_EQ(decode_image_header(out, &back), Status::bad_image_header);
  h.subvolume_offset[2] = 0;
  h.scalar_type = 9;  // no such type
  encode_image_header(h, out);
  EXPECT_EQ(decode_image_header(out, &back), Status::bad_image_header);
  EXPECT_EQ(decode_image_header(std::span(out).first(71), &back), Status::truncated);
}

}  // namespace
}  // namespace vista::igtl
