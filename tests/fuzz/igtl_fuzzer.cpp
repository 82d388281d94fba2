// libFuzzer target for the NIU link's OpenIGTLink decoder: header, body check, extended
// header and IMAGE header from any bytes; no input may crash, hang or read out of bounds.
#include <cstddef>
#include <cstdint>
#include <span>

#include "io/niu/igtl_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vista::igtl;
  const std::span<const uint8_t> in(data, size);
  Header h;
  if (decode_header(in, &h) != Status::ok) return 0;
  const auto body = in.subspan(kHeaderSize);
  (void)check_body(h, body);
  std::span<const uint8_t> content = body.first(std::min<size_t>(body.size(), size_t(h.body_size)));
  if (h.version == 2) {
    ExtendedHeader e;
    if (decode_extended(content, &e) != Status::ok) return 0;
    content = content.subspan(e.size);
  }
  ImageHeader img;
  if (decode_image_header(content, &img) == Status::ok) (void)img.data_bytes();
  return 0;
}
