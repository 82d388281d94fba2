// Column-major 3x4, as OpenIGTLink's igtlTransformMessage packs it.
#include "io/niu/igtl_transform.h"

#include <cmath>

#include "io/niu/big_endian.h"

namespace vista::igtl {

void encode_transform(const glm::dmat4& m, std::span<uint8_t, kTransformContentSize> out) {
  uint8_t* p = out.data();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r, p += 4) put_be_float(p, float(m[c][r]));
}

Status decode_transform(std::span<const uint8_t> content, glm::dmat4* m) {
  if (content.size() != kTransformContentSize) return Status::bad_content;
  glm::dmat4 out(1.0);
  const uint8_t* p = content.data();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r, p += 4) {
      const float v = get_be_float(p);
      if (!std::isfinite(v)) return Status::bad_content;
      out[c][r] = v;
    }
  *m = out;
  return Status::ok;
}

}  // namespace vista::igtl
