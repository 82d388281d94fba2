// OpenIGTLink IMAGE geometry and tracked 2D frames as a PlusServer sends them: the matrix maps
// pixel indices to the sender's frame about the image centre, (size - 1) / 2 (OpenIGTLink's and
// 3D Slicer's convention, which PLUS follows). Pure and allocation-free.
#pragma once

#include <glm/mat4x4.hpp>
#include <span>

#include "io/niu/dose_slab.h"

namespace vista::igtl {

// Voxel index (i, j, k) to the sender's coordinates, exactly as sent: the columns carry the
// spacing (and any scale or shear of a calibration), the coordinate flag is not applied.
glm::dmat4 image_to_frame(const ImageHeader& image);
// The inverse: the header's matrix (columns and centre) for `T_frame_index`, given its size.
void set_image_to_frame(ImageHeader* image, const glm::dmat4& T_frame_index);

// An 8-bit grey frame (one slice, the whole image in one message).
struct GreyFrame {
  ImageHeader image;
  std::span<const uint8_t> pixels;  // width x height bytes, rows in order
  int width() const { return image.size[0]; }
  int height() const { return image.size[1]; }
};
// bad_image_header unless it is one component of uint8 or int8, one slice, not a sub-volume;
// bad_content when the data's size is not what the header says or the matrix is not finite.
Status decode_grey_frame(std::span<const uint8_t> content, GreyFrame* frame);

}  // namespace vista::igtl
