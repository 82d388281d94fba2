// Dose slabs as OpenIGTLink IMAGE content: a run of k slices of the dose grid as 8-bit,
// 16-bit or float voxels, and the DOSE_BEGIN / DOSE_END status text that frames a revision.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/grid_geometry.h"
#include "io/niu/igtl_codec.h"

namespace vista::igtl {

// OpenIGTLink scalar type numbers.
enum class DoseVoxel : uint8_t { u8 = 3, u16 = 5, f32 = 10 };
const char* voxel_name(DoseVoxel v);  // "u8", "u16", "f32"
std::optional<DoseVoxel> parse_voxel(std::string_view name);
inline size_t voxel_bytes(DoseVoxel v) {
  return v == DoseVoxel::u8 ? 1 : v == DoseVoxel::u16 ? 2 : 4;
}
// Gy per integer step so the grid's maximum maps to the type's top value (1 for float).
float voxel_scale(DoseVoxel v, float max_dose);

size_t dose_slab_content_size(const GridGeometry& grid, int slices, DoseVoxel voxel);
// Writes slices [k0, k0 + slices) of `dose` (x fastest, the whole grid) as IMAGE content,
// LPS, little-endian voxels, the matrix giving the grid's centre as OpenIGTLink does.
void encode_dose_slab(const GridGeometry& grid, const float* dose, int k0, int slices,
                      DoseVoxel voxel, float scale, std::span<uint8_t> out);

struct DoseSlab {
  ImageHeader image;
  std::span<const uint8_t> voxels;
};
// Refuses multi-component images and data whose size is not what the header says.
Status decode_dose_slab(std::span<const uint8_t> content, DoseSlab* slab);
// The whole grid a slab belongs to, in LPS (RAS senders converted); false if an axis is zero
// or not finite.
bool slab_grid(const ImageHeader& image, GridGeometry* grid);
// Converts the slab's voxels (times `scale` for integer types) into `grid_voxels`, the whole
// grid x fastest. Non-finite float voxels become 0 and are counted in the return value.
size_t copy_slab_voxels(const DoseSlab& slab, float scale, float* grid_voxels);

// What DOSE_BEGIN and DOSE_END say about a revision, as "key=value" words.
struct RevisionInfo {
  uint32_t revision = 0;
  DoseVoxel voxel = DoseVoxel::f32;
  float scale = 1.0f;       // Gy per step
  int slices = 0;           // slices in the revision
  uint32_t edits = 0;       // the newest edit id included
  double compute_ms = 0.0;  // engine time for this revision
  int64_t computed_ns = 0;  // engine's monotonic clock when the revision was complete
  bool coarse = false;      // a coarse-first pass (a coarser grid); the full one follows
};
std::string format_revision(const RevisionInfo& r);
// Unknown keys are ignored; false when a known key's value does not parse.
bool parse_revision(std::string_view text, RevisionInfo* r);

}  // namespace vista::igtl
