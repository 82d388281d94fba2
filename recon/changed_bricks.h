// The bricks within a radius of those a reconstruction changed since a generation: what the
// hole filler must refill and what a published copy must refresh. Header-only: a loop the
// caller's body is inlined into, on real-time threads.
#pragma once

#include <algorithm>
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

namespace vista::recon {

// Calls visit(brick index, x fastest) for each brick within `radius` bricks (a cube) of one
// whose stamp is newer than `since`; a brick near several changed ones is visited once per each.
template <typename Visit>
void for_bricks_near_changed(const std::vector<uint64_t>& stamps, glm::ivec3 bricks, uint64_t since,
                             int radius, Visit&& visit) {
  const glm::ivec3 nb = bricks;
  for (int bz = 0; bz < nb.z; ++bz)
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx) {
        if (stamps[size_t(bx + nb.x * (by + nb.y * bz))] <= since) continue;
        for (int z = std::max(0, bz - radius); z <= std::min(nb.z - 1, bz + radius); ++z)
          for (int y = std::max(0, by - radius); y <= std::min(nb.y - 1, by + radius); ++y)
            for (int x = std::max(0, bx - radius); x <= std::min(nb.x - 1, bx + radius); ++x)
              visit(size_t(x + nb.x * (y + nb.y * z)));
      }
}

}  // namespace vista::recon
