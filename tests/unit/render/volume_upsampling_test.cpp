// Trilinear upsampling against functions it must reproduce exactly, and its refusals.
#include "render/volume_upsampling.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace vista {
namespace {

// A function linear in each index is its own trilinear interpolant, so the fine grid holds
// it exactly at every fine voxel, whatever the thread count.
TEST(VolumeUpsampling, ReproducesATrilinearFunctionExactly) {
  GridGeometry g;
  g.dims = {7, 5, 4};
  g.spacing = {1.0, 0.5, 2.0};
  g.origin = {-3.0, 2.0, 10.0};
  auto f = [](double i, double j, double k) {
    return 100.0 + 3.0 * i - 2.0 * j + 5.0 * k + i * j * k;
  };
  std::vector<float> v(size_t(g.voxel_count()));
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i)
        v[size_t(i + g.dims.x * (j + g.dims.y * k))] = float(f(i, j, k));
  const ScalarVolume source{g, v};
  for (int factor : {1, 2, 3}) {
    for (int threads : {1, 2}) {
      const ScalarVolume up = upsample_volume(source, factor, threads);
      const glm::ivec3 n = up.geometry.dims;
      ASSERT_EQ(n, (g.dims - 1) * factor + 1);
      EXPECT_EQ(up.geometry.spacing, g.spacing / double(factor));
      EXPECT_EQ(up.geometry.origin, g.origin);  // the same box
      EXPECT_EQ(up.geometry.patient_from_index(glm::dvec3(n - 1)),
                g.patient_from_index(glm::dvec3(g.dims - 1)));
      for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
          for (int i = 0; i < n.x; ++i)
            ASSERT_NEAR(up.at(i + int64_t(n.x) * (j + int64_t(n.y) * k)),
                        f(double(i) / factor, double(j) / factor, double(k) / factor), 1e-4)
                << i << "," << j << "," << k << " factor " << factor;
    }
  }
}

TEST(VolumeUpsampling, WholeNumberGridsStayWholeAndRoundToTheNearest) {
  GridGeometry g;
  g.dims = {2, 2, 2};
  g.spacing = {1.0, 1.0, 1.0};
  std::vector<uint16_t> v = {0, 3, 0, 3, 0, 3, 0, 3};  // 3 i
  const ScalarVolume up = upsample_volume(ScalarVolume{g, v}, 4);
  ASSERT_EQ(up.type(), VoxelType::u16);
  const std::vector<uint16_t>& u = std::get<std::vector<uint16_t>>(up.voxels);
  // 3 i / 4 for i = 0..4: 0, 0.75, 1.5, 2.25, 3 -> 0, 1, 2, 2, 3.
  const uint16_t want[] = {0, 1, 2, 2, 3};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(u[size_t(i)], want[i]) << i;
}

TEST(VolumeUpsampling, RefusesFactorsOutsideOneToFour) {
  GridGeometry g;
  g.dims = {2, 2, 2};
  g.spacing = {1.0, 1.0, 1.0};
  const ScalarVolume s{g, std::vector<float>(8, 1.0f)};
  EXPECT_THROW(upsample_volume(s, 0), InputError);
  EXPECT_THROW(upsample_volume(s, 5), InputError);
}

}  // namespace
}  // namespace vista
