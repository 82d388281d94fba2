// Geometry of an external photon beam in patient space (IEC 61217 angles, head-first supine).
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <string>

namespace vista {

// A multileaf collimator's leaf pairs, projected to the isocentre plane (mm). Fixed capacity
// so a beam stays a plain value that real-time threads can copy without allocating.
inline constexpr int kMaxLeafPairs = 80;
struct LeafBank {
  int pairs = 0;              // 0: no MLC
  bool moves_along_x = true;  // MLCX (leaves travel along x) or MLCY
  // Pair p spans [boundaries[p], boundaries[p+1]] across the direction of travel; its bank A
  // leaf tip (negative side, first half of LeafJawPositions) and bank B leaf tip.
  std::array<double, kMaxLeafPairs + 1> boundaries_mm{};
  std::array<double, kMaxLeafPairs> bank_a_mm{}, bank_b_mm{};
};

// A beam as a treatment plan states it. Jaw positions are at the isocentre plane (mm), in the
// beam-limiting-device frame: x along the X jaws, y along the Y jaws.
struct Beam {
  std::string name;
  glm::dvec3 isocentre{0.0};  // patient LPS, mm
  double gantry_deg = 0.0;
  double collimator_deg = 0.0;
  double couch_deg = 0.0;
  double sad_mm = 1000.0;
  double x1_mm = -50.0, x2_mm = 50.0, y1_mm = -50.0, y2_mm = 50.0;
  double weight = 1.0;     // relative weight, or the beam's meterset (MU) from a plan
  double energy_mv = 6.0;  // nominal energy
  LeafBank mlc;
};

// Orthonormal beam frame in patient space: the source sits at isocentre - axis * sad.
struct BeamFrame {
  glm::dvec3 source;
  glm::dvec3 axis;     // unit, from source towards isocentre
  glm::dvec3 field_x;  // unit, collimator x direction
  glm::dvec3 field_y;  // unit, collimator y direction
};

// For a head-first supine patient: IEC X = patient left (+L), IEC Y = superior (+S),
// IEC Z = anterior (-P). Gantry 0 puts the source anterior; gantry 90 on the patient's left.
BeamFrame beam_frame(const Beam& beam);

// The four field corners at distance `distance_mm` from the source along the axis,
// ordered (x1,y1), (x2,y1), (x2,y2), (x1,y2).
std::array<glm::dvec3, 4> field_corners(const Beam& beam, double distance_mm);

}  // namespace vista
