// Beam model commissioning by Levenberg-Marquardt, and agreement metrics against measurements.
#include "sim/dose/commissioning.h"

#include <Eigen/Core>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "sim/dose/photon_beam_model.h"

namespace vista {
namespace {

constexpr double kRefDepth = 100.0, kRefSsd = 900.0;

double axis_dose(const PhotonBeamParameters& m, double field, double ssd, double d) {
  return water_dose_per_mu(m, square_field(field), ssd, d, 0.0, 0.0);
}

// Profile model in percent of its own axis value, at the measurement positions.
std::vector<double> model_profile(const PhotonBeamParameters& m, const Profile& p) {
  const Beam b = square_field(p.field_mm);
  const double axis = water_dose_per_mu(m, b, p.ssd_mm, p.depth_mm, 0.0, 0.0);
  std::vector<double> out;
  for (double x : p.position_mm) {
    const double d = p.along_jaws ? water_dose_per_mu(m, b, p.ssd_mm, p.depth_mm, 0.0, x)
                                  : water_dose_per_mu(m, b, p.ssd_mm, p.depth_mm, x, 0.0);
    out.push_back(axis > 0.0 ? 100.0 * d / axis : 0.0);
  }
  return out;
}

// Free parameters mapped from unconstrained fit variables: positive ones through exp,
// fractions through a logistic, the horn linearly. Keeps every trial model physical.
using Domain = PhotonBeamParameters::Domain;
constexpr double kAnyScale = 1e-6;  // the horn is of order 1e-5 per mm^2

std::array<double, PhotonBeamParameters::kFree> to_model(const Eigen::VectorXd& x) {
  const auto domain = PhotonBeamParameters::free_domains();
  std::array<double, PhotonBeamParameters::kFree> v{};
  for (int i = 0; i < PhotonBeamParameters::kFree; ++i)
    v[size_t(i)] = domain[size_t(i)] == Domain::positive   ? std::exp(x[i])
                   : domain[size_t(i)] == Domain::fraction ? 1.0 / (1.0 + std::exp(-x[i]))
                                                           : x[i] * kAnyScale;
  return v;
}

Eigen::VectorXd to_fit(const std::array<double, PhotonBeamParameters::kFree>& v) {
  const auto domain = PhotonBeamParameters::free_domains();
  Eigen::VectorXd x(PhotonBeamParameters::kFree);
  for (int i = 0; i < PhotonBeamParameters::kFree; ++i) {
    const double p = v[size_t(i)];
    const double q = std::clamp(p, 1e-6, 1 - 1e-6);
    x[i] = domain[size_t(i)] == Domain::positive   ? std::log(std::max(p, 1e-9))
           : domain[size_t(i)] == Domain::fraction ? std::log(q / (1 - q))
                                                   : p / kAnyScale;
  }
  return x;
}

struct Residuals {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const MeasuredBeamData* data;
  PhotonBeamParameters base;
  int n_values;

  int inputs() const { return PhotonBeamParameters::kFree; }
  int values() const { return n_values; }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    PhotonBeamParameters m = base;
    m.set_free(to_model(x));
    int k = 0;
    for (const DepthDoseCurve& c : data->depth_doses) {
      const std::vector<double> pdd = model_pdd(m, c.field_mm, c.ssd_mm, c.depth_mm);
      for (size_t i = 0; i < pdd.size(); ++i) {
        // The build-up region (electron contamination) counts less than the rest.
        const double w = c.depth_mm[i] < 5.0 ? 0.3 : 3.0;
        f[k++] = w * (pdd[i] - c.percent[i]);
      }
    }
    for (const Profile& p : data->profiles) {
      const std::vector<double> prof = model_profile(m, p);
      for (size_t i = 0; i < prof.size(); ++i) f[k++] = 0.5 * (prof[i] - p.percent[i]);
    }
    if (const auto it = data->factors.find("output_factor_5x5_rel_10x10");
        it != data->factors.end())
      f[k++] = 1000.0 *
               (axis_dose(m, 50.0, kRefSsd, kRefDepth) / axis_dose(m, 100.0, kRefSsd, kRefDepth) -
                it->second);
    for (; k < n_values; ++k) f[k] = 0.0;
    return 0;
  }
};

}  // namespace

std::vector<double> model_pdd(const PhotonBeamParameters& m, double field_mm, double ssd_mm,
                              const std::vector<double>& depths_mm, double* dmax_mm) {
  // The maximum on a 0.1 mm grid over the first 60 mm, refined by a parabola.
  double best = -1.0, at = 0.0;
  for (double d = 0.0; d <= 60.0; d += 0.1) {
    const double v = axis_dose(m, field_mm, ssd_mm, d);
    if (v > best) best = v, at = d;
  }
  if (at > 0.1) {
    const double a = axis_dose(m, field_mm, ssd_mm, at - 0.1),
                 c = axis_dose(m, field_mm, ssd_mm, at + 0.1);
    const double denom = a - 2 * best + c;
    if (denom < 0) at += 0.05 * (a - c) / denom;
  }
  const double top = std::max(best, axis_dose(m, field_mm, ssd_mm, at));
  if (dmax_mm) *dmax_mm = at;
  std::vector<double> out;
  for (double d : depths_mm)
    out.push_back(top > 0 ? 100.0 * axis_dose(m, field_mm, ssd_mm, d) / top : 0.0);
  return out;
}

double measured_dmax_mm(const DepthDoseCurve& c) {
  const double top = *std::max_element(c.percent.begin(), c.percent.end());
  // Least-squares parabola through the points within 1 % of the top.
  Eigen::MatrixXd A(0, 3);
  Eigen::VectorXd y(0);
  for (size_t i = 0; i < c.percent.size(); ++i)
    if (c.percent[i] >= top - 1.0) {
      A.conservativeResize(A.rows() + 1, 3);
      y.conservativeResize(y.size() + 1);
      const double d = c.depth_mm[i];
      A.row(A.rows() - 1) << d * d, d, 1.0;
      y[y.size() - 1] = c.percent[i];
    }
  if (A.rows() < 3)
    throw InputError(c.depth_mm.empty() ? "" : "depth dose", "too few points near the maximum");
  const Eigen::Vector3d q = A.colPivHouseholderQr().solve(y);
  if (!(q[0] < 0.0)) throw InputError("depth dose", "no maximum in the data");
  return -q[1] / (2.0 * q[0]);
}

std::pair<double, double> penumbra_80_20_mm(const std::vector<double>& x,
                                            const std::vector<double>& v) {
  // The crossings nearest the axis on each side.
  auto crossing = [&](double level, int dir) {
    size_t centre = 0;
    for (size_t i = 1; i < x.size(); ++i)
      if (std::abs(x[i]) < std::abs(x[centre])) centre = i;
    for (size_t i = centre; dir > 0 ? i + 1 < x.size() : i > 0; i = dir > 0 ? i + 1 : i - 1) {
      const size_t j = dir > 0 ? i + 1 : i - 1;
      if ((v[i] - level) * (v[j] - level) <= 0.0 && v[i] != v[j])
        return x[i] + (x[j] - x[i]) * (level - v[i]) / (v[j] - v[i]);
    }
    return double(NAN);
  };
  return {std::abs(crossing(20, -1) - crossing(80, -1)),
          std::abs(crossing(20, 1) - crossing(80, 1))};
}

BeamAgreement compare_with_measurements(const PhotonBeamParameters& m,
                                        const MeasuredBeamData& data) {
  BeamAgreement out;
  char name[96];
  for (const DepthDoseCurve& c : data.depth_doses) {
    CurveAgreement a;
    std::snprintf(name, sizeof name, "PDD %gx%g cm SSD %g cm", c.field_mm / 10, c.field_mm / 10,
                  c.ssd_mm / 10);
    a.what = name;
    double dmax = 0.0;
    const std::vector<double> pdd = model_pdd(m, c.field_mm, c.ssd_mm, c.depth_mm, &dmax);
    const double measured = measured_dmax_mm(c);
    a.dmax_error_mm = dmax - measured;
    for (size_t i = 0; i < pdd.size(); ++i)
      if (c.depth_mm[i] >= measured)
        a.max_error_pct = std::max(a.max_error_pct, std::abs(pdd[i] - c.percent[i]));
    out.curves.push_back(a);
  }
  for (const Profile& p : data.profiles) {
    CurveAgreement a;
    std::snprintf(name, sizeof name, "profile %gx%g cm depth %g mm %s", p.field_mm / 10,
                  p.field_mm / 10, p.depth_mm,
                  p.along_jaws ? "inplane (jaws)" : "crossplane (MLC)");
    a.what = name;
    // The model on a fine grid for its penumbra; at the measured points for the in-field error.
    Profile fine = p;
    fine.position_mm.clear();
    for (double x = p.position_mm.front(); x <= p.position_mm.back(); x += 0.1)
      fine.position_mm.push_back(x);
    const auto mp = penumbra_80_20_mm(fine.position_mm, model_profile(m, fine));
    const auto pp = penumbra_80_20_mm(p.position_mm, p.percent);
    a.penumbra_error_mm = std::max(std::abs(mp.first - pp.first), std::abs(mp.second - pp.second));
    const std::vector<double> at = model_profile(m, p);
    for (size_t i = 0; i < at.size(); ++i)
      if (p.percent[i] >= 80.0)
        a.in_field_error_pct = std::max(a.in_field_error_pct, std::abs(at[i] - p.percent[i]));
    out.curves.push_back(a);
  }
  out.output_factor_5x5 =
      axis_dose(m, 50.0, kRefSsd, kRefDepth) / axis_dose(m, 100.0, kRefSsd, kRefDepth);
  return out;
}

CommissioningResult commission(const MeasuredBeamData& data, const PhotonBeamParameters& start) {
  Residuals r{&data, start, 0};
  for (const DepthDoseCurve& c : data.depth_doses) r.n_values += int(c.depth_mm.size());
  for (const Profile& p : data.profiles) r.n_values += int(p.position_mm.size());
  r.n_values += 1;
  if (r.n_values < PhotonBeamParameters::kFree * 4)
    throw InputError(data.source, "too few measurements to fit");
  Eigen::NumericalDiff<Residuals> diff(r);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residuals>> lm(diff);
  lm.parameters.maxfev = 4000;
  lm.parameters.xtol = 1e-10;
  lm.parameters.ftol = 1e-10;
  Eigen::VectorXd x = to_fit(start.free());
  lm.minimize(x);
  CommissioningResult out;
  out.model = start;
  out.model.set_free(to_model(x));
  out.iterations = int(lm.iter);
  Eigen::VectorXd f(r.n_values);
  r(x, f);
  out.rms_residual = std::sqrt(f.squaredNorm() / double(r.n_values));
  // Calibration: Gy per MU at 10 cm depth, SSD 90, 10x10 (the clinic's cGy/MU there).
  const auto cal = data.factors.find("dose_per_MU_d10_SSD90_10x10");
  if (cal == data.factors.end())
    throw InputError(data.source, "no dose_per_MU_d10_SSD90_10x10 calibration");
  out.model.gy_per_mu = 1.0;
  out.model.gy_per_mu = 0.01 * cal->second / axis_dose(out.model, 100.0, kRefSsd, kRefDepth);
  return out;
}

}  // namespace vista
