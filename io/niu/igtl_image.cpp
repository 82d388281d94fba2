// IMAGE geometry about the image centre, and grey frames.
#include "io/niu/igtl_image.h"

#include <cmath>

namespace vista::igtl {

glm::dmat4 image_to_frame(const ImageHeader& h) {
  glm::dmat4 m(1.0);
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) m[a][c] = double(h.matrix[size_t(3 * a + c)]);
  glm::dvec3 corner(h.matrix[9], h.matrix[10], h.matrix[11]);
  for (int a = 0; a < 3; ++a)
    corner -= glm::dvec3(m[a]) * (0.5 * (double(h.size[size_t(a)]) - 1.0));
  m[3] = glm::dvec4(corner, 1.0);
  return m;
}

void set_image_to_frame(ImageHeader* h, const glm::dmat4& T) {
  glm::dvec3 centre(T[3]);
  for (int a = 0; a < 3; ++a) {
    centre += glm::dvec3(T[a]) * (0.5 * (double(h->size[size_t(a)]) - 1.0));
    for (int c = 0; c < 3; ++c) h->matrix[size_t(3 * a + c)] = float(T[a][c]);
  }
  for (int c = 0; c < 3; ++c) h->matrix[size_t(9 + c)] = float(centre[c]);
}

Status decode_grey_frame(std::span<const uint8_t> content, GreyFrame* f) {
  DoseSlab slab;
  const Status s = decode_dose_slab(content, &slab);
  if (s != Status::ok) return s;
  const ImageHeader& h = slab.image;
  if ((h.scalar_type != 2 && h.scalar_type != 3) || h.size[2] != 1 || h.subvolume_size != h.size)
    return Status::bad_image_header;
  for (const float v : h.matrix)
    if (!std::isfinite(v)) return Status::bad_content;
  f->image = h;
  f->pixels = slab.voxels;
  return Status::ok;
}

}  // namespace vista::igtl
