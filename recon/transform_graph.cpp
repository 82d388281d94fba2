// Breadth-first search over the frames; a handful of edges, so no index is kept.
#include "recon/transform_graph.h"

#include <map>
#include <queue>

namespace vista::recon {

void TransformGraph::set(std::string_view from, std::string_view to, const glm::dmat4& m,
                         bool valid) {
  for (Edge& e : edges_)
    if (e.from == from && e.to == to) {
      e.m = m;
      e.valid = valid;
      return;
    }
  edges_.push_back({std::string(from), std::string(to), m, valid});
}

bool TransformGraph::resolve(std::string_view from, std::string_view to, glm::dmat4* out,
                             bool* valid) const {
  struct Reached {
    glm::dmat4 to_start_from;  // maps `from` coordinates into this frame
    bool valid;
  };
  std::map<std::string, Reached, std::less<>> reached;
  std::queue<std::string> open;
  reached[std::string(from)] = {glm::dmat4(1.0), true};
  open.push(std::string(from));
  while (!open.empty()) {
    const std::string frame = open.front();
    open.pop();
    const Reached here = reached[frame];
    if (frame == to) {
      *out = here.to_start_from;
      *valid = here.valid;
      return true;
    }
    for (const Edge& e : edges_) {
      const bool forward = e.from == frame, backward = e.to == frame;
      if (!forward && !backward) continue;
      const std::string& next = forward ? e.to : e.from;
      if (reached.count(next)) continue;
      const glm::dmat4 step = forward ? e.m : glm::inverse(e.m);
      reached[next] = {step * here.to_start_from, here.valid && e.valid};
      open.push(next);
    }
  }
  return false;
}

}  // namespace vista::recon
