// The calibration chain; the tracker rotation's nearest rotation with Eigen's SVD.
#include "recon/calibration_chain.h"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "core/error.h"

namespace vista::recon {

glm::dmat4 image_to_reference(const glm::dmat4& reference_to_tracker,
                              const glm::dmat4& probe_to_tracker,
                              const glm::dmat4& image_to_probe) {
  return glm::inverse(reference_to_tracker) * probe_to_tracker * image_to_probe;
}

glm::dmat4 mf_from_stored(std::string_view orientation, int width, int height) {
  const std::string_view o = orientation.substr(0, std::min<size_t>(orientation.size(), 2));
  glm::dmat4 m(1.0);
  if (o.empty() || o == "MF") return m;
  const bool ok = o.size() == 2 && (o[0] == 'M' || o[0] == 'U') && (o[1] == 'F' || o[1] == 'N');
  if (!ok)
    throw InputError("UltrasoundImageOrientation",
                     "'" + std::string(orientation) + "' is not one of MF, MN, UF, UN");
  if (o[0] == 'U') m[0][0] = -1.0, m[3][0] = width - 1.0;
  if (o[1] == 'N') m[1][1] = -1.0, m[3][1] = height - 1.0;
  return m;
}

bool rigid_pose_from_matrix(const glm::dmat4& m, Pose* out, double* deviation) {
  Eigen::Matrix3d a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a(r, c) = m[c][r];
  const glm::dvec3 t(m[3]);
  if (!a.allFinite() || !std::isfinite(t.x + t.y + t.z)) return false;
  const double dev = (a.transpose() * a - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (deviation) *deviation = dev;
  // Beyond a percent the block is a scale or a shear, not a tracker's rotation with round-off.
  if (dev > 1e-2 || a.determinant() <= 0) return false;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  const Eigen::Quaterniond q(r);
  out->position = t;
  out->orientation = glm::normalize(glm::dquat(q.w(), q.x(), q.y(), q.z()));  // GLM: w first
  return true;
}

}  // namespace vista::recon
