// Signals extracted per frame and per pose, then a brute-force lag search: a few thousand
// lags over a few hundred samples is milliseconds, and has no local minima to get stuck in.
#include "recon/temporal_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vista::recon {

std::optional<double> reflector_depth(const uint8_t* pixels, size_t row_stride,
                                      const FrameMask& mask) {
  const int w = mask.width(), h = mask.height();
  std::vector<double> peaks;
  for (int x = 0; x < w; x += 2) {
    int best_y = -1, last_y = -1, sum = 0, best = 0, n = 0;
    long total = 0;
    for (int y = 0; y < h; ++y) {
      const int v = mask.inside(x, y) ? pixels[size_t(y) * row_stride + size_t(x)] : 0;
      sum += v;
      total += v;
      ++n;
      if (y >= 5) sum -= mask.inside(x, y - 5) ? pixels[size_t(y - 5) * row_stride + size_t(x)] : 0;
      if (y >= 4 && sum > best)
        best = sum, best_y = last_y = y - 2;
      else if (y >= 4 && sum == best)
        last_y = y - 2;
    }
    // A clear peak: the 5-row window well above the column's mean.
    if (best_y >= 0 && n > 0 && double(best) / 5.0 > 2.0 * double(total) / double(n) + 10.0)
      peaks.push_back(0.5 * (best_y + last_y));  // the middle of a plateau of equal windows
  }
  if (peaks.size() * 4 < size_t(w / 2)) return std::nullopt;
  std::nth_element(peaks.begin(), peaks.begin() + long(peaks.size() / 2), peaks.end());
  return peaks[peaks.size() / 2];
}

std::vector<TimedValue> principal_motion(std::span<const TimedPose> poses) {
  std::vector<const TimedPose*> valid;
  for (const TimedPose& p : poses)
    if (p.valid) valid.push_back(&p);
  std::vector<TimedValue> out;
  if (valid.size() < 2) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const TimedPose* p : valid)
    mean += Eigen::Vector3d(p->pose.position.x, p->pose.position.y, p->pose.position.z);
  mean /= double(valid.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const TimedPose* p : valid) {
    const Eigen::Vector3d d =
        Eigen::Vector3d(p->pose.position.x, p->pose.position.y, p->pose.position.z) - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);  // largest eigenvalue last
  for (const TimedPose* p : valid) {
    const Eigen::Vector3d d =
        Eigen::Vector3d(p->pose.position.x, p->pose.position.y, p->pose.position.z) - mean;
    out.push_back({double(p->t_ns) * 1e-9, d.dot(axis)});
  }
  return out;
}

namespace {
// Linear interpolation of a time-sorted signal; false outside it.
bool at(std::span<const TimedValue> s, double t, double* v) {
  if (s.empty() || t < s.front().t_s || t > s.back().t_s) return false;
  const auto it = std::lower_bound(s.begin(), s.end(), t,
                                   [](const TimedValue& a, double x) { return a.t_s < x; });
  if (it == s.begin()) return *v = it->value, true;
  const TimedValue &b = *it, &a = *(it - 1);
  const double f = b.t_s > a.t_s ? (t - a.t_s) / (b.t_s - a.t_s) : 0.0;
  *v = a.value + (b.value - a.value) * f;
  return true;
}

struct Fit {
  double msd = INFINITY, correlation = 0;
  size_t n = 0;
};

// Both signals over their overlap at this lag, normalised; the mean squared difference after
// matching the tracker's sign to the video's.
Fit compare(std::span<const TimedValue> video, std::span<const TimedValue> tracker, double lag) {
  std::vector<double> a, b;
  for (const TimedValue& v : video) {
    double x;
    if (!at(tracker, v.t_s + lag, &x)) continue;
    a.push_back(v.value);
    b.push_back(x);
  }
  Fit f;
  f.n = a.size();
  if (f.n < 8) return f;
  auto normalise = [](std::vector<double>& s) {
    double m = 0, q = 0;
    for (double x : s) m += x;
    m /= double(s.size());
    for (double x : s) q += (x - m) * (x - m);
    const double sd = std::sqrt(q / double(s.size()));
    for (double& x : s) x = sd > 0 ? (x - m) / sd : 0.0;
    return sd > 0;
  };
  if (!normalise(a) || !normalise(b)) return f;
  double c = 0;
  for (size_t i = 0; i < f.n; ++i) c += a[i] * b[i];
  c /= double(f.n);
  const double sign = c < 0 ? -1.0 : 1.0;
  double d = 0;
  for (size_t i = 0; i < f.n; ++i) d += (a[i] - sign * b[i]) * (a[i] - sign * b[i]);
  f.msd = d / double(f.n);
  f.correlation = std::abs(c);
  return f;
}
}  // namespace

LagEstimate estimate_lag(std::span<const TimedValue> video, std::span<const TimedValue> tracker,
                         double max_lag_s, double step_s) {
  LagEstimate e;
  if (video.size() < 8 || tracker.size() < 8) {
    e.why = "too few samples (need 8 frames with the reflector and 8 poses)";
    return e;
  }
  const int steps = int(std::ceil(max_lag_s / step_s));
  int best = -1;
  std::vector<Fit> fits;
  for (int i = -steps; i <= steps; ++i) {
    const double lag = i * step_s;
    fits.push_back(compare(video, tracker, lag));
    e.curve.push_back({lag, fits.back().msd});
    // Ignore lags that leave less than half the video overlapping.
    if (fits.back().n * 2 >= video.size() && (best < 0 || fits.back().msd < fits[size_t(best)].msd))
      best = int(fits.size()) - 1;
  }
  if (best < 0 || !std::isfinite(fits[size_t(best)].msd)) {
    e.why = "the signals do not overlap, or one of them does not move";
    return e;
  }
  double lag = (best - steps) * step_s;
  if (best > 0 && best + 1 < int(fits.size())) {
    // Parabola through the minimum and its neighbours.
    const double y0 = fits[size_t(best - 1)].msd, y1 = fits[size_t(best)].msd,
                 y2 = fits[size_t(best + 1)].msd;
    const double den = y0 - 2 * y1 + y2;
    if (std::isfinite(den) && den > 0) lag += 0.5 * (y0 - y2) / den * step_s;
  }
  if (best == 0 || best + 1 == int(fits.size())) {
    e.why = "the best lag lies at the end of the search range; widen it";
    return e;
  }
  e.lag_s = lag;
  e.correlation = compare(video, tracker, lag).correlation;
  // Two views of one up-and-down motion agree closely once aligned; anything less is not
  // such a recording, and a lag from it would be noise.
  e.ok = e.correlation >= kMinCorrelation;
  if (!e.ok) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "the aligned signals correlate only %.2f (at least %.2f is needed): this does "
                  "not look like a flat target imaged while the probe moved up and down",
                  e.correlation, kMinCorrelation);
    e.why = why;
  }
  return e;
}

}  // namespace vista::recon
