// The commissioned 6 MV model against the measurements it was fitted to, what it predicts
// beyond them, its machine file, and the hard cases of its arithmetic.
#include "sim/dose/photon_beam_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/error.h"
#include "io/beam_model_file.h"
#include "io/measured_beam_data.h"
#include "sim/dose/commissioning.h"
#include "tests/support/dicom_tools.h"

namespace vista {
namespace {

const std::filesystem::path kMachine =
    std::filesystem::path(VISTA_SOURCE_DIR) / "sim/dose/machines/elekta_6mv.toml";

class Commissioned : public ::testing::Test {
 protected:
  void SetUp() override {
    model = read_beam_model(kMachine);
    const auto dir = test::shared_data() / "dose";
    if (!std::filesystem::exists(dir / "elekta_6MV_ssd90_pdd.csv"))
      GTEST_SKIP() << "needs ../shared/data/dose (the measured 6 MV data)";
    data = read_measured_beam_data(dir);
  }
  void expect_reproduces(const PhotonBeamParameters& m) {
    const BeamAgreement a = compare_with_measurements(m, data);
    ASSERT_EQ(a.curves.size(), 18u);  // 2 depth doses, 16 profiles
    for (const CurveAgreement& c : a.curves) {
      if (c.what.rfind("PDD", 0) == 0) {
        EXPECT_LE(c.max_error_pct, 1.0) << c.what;  // beyond the build-up region
        EXPECT_LE(std::abs(c.dmax_error_mm), 2.0) << c.what;
      } else {
        EXPECT_LE(c.penumbra_error_mm, 1.0) << c.what;  // 80 % - 20 %
      }
    }
    EXPECT_NEAR(a.output_factor_5x5, data.factors.at("output_factor_5x5_rel_10x10"), 0.01);
  }
  PhotonBeamParameters model;
  MeasuredBeamData data;
};

double dose(const PhotonBeamParameters& m, double field, double ssd, double depth) {
  return water_dose_per_mu(m, square_field(field), ssd, depth, 0.0, 0.0);
}

TEST_F(Commissioned, MachineFileReproducesTheMeasurements) {
  expect_reproduces(model);
  // The clinic's calibration: 0.812 cGy/MU at 10 cm depth, SSD 90, 10 x 10.
  EXPECT_NEAR(dose(model, 100, 900, 100), 0.00812, 0.00812 * 1e-3);
}

TEST_F(Commissioned, PredictsOtherSsdsThatWereNotFitted) {
  // Fitted at SSD 90 only; the clinic's SSD 90 / SSD 100 ratio at 10 cm depth (10 x 10) and
  // the SSD 100 PDD at 10 cm that its calibration implies.
  EXPECT_NEAR(dose(model, 100, 900, 100) / dose(model, 100, 1000, 100),
              data.factors.at("ratio_d10_SSD90_over_d10_SSD100"), 0.01 * 1.203);
  EXPECT_NEAR(model_pdd(model, 100, 1000, {100.0})[0], 67.5, 0.675);
}

TEST_F(Commissioned, PredictsSmallFieldOutputFactorsOfOtherElektaMachines) {
  // Fitted on 5 x 5 and 10 x 10 cm only. IROC Houston (then the RPC) measured Elekta 6 MV
  // output factors relative to 10 x 10 on many machines (Followill et al., J Appl Clin Med
  // Phys 13(5):282, 2012, Table 2): 6 x 6 0.930 (sd 0.010), 4 x 4 0.878 (0.015), 3 x 3 0.842
  // (0.012), 2 x 2 0.790 (0.007); at 10 cm depth, SSD 100. Within two standard deviations of
  // that spread between machines:
  const double ref = dose(model, 100, 1000, 100);
  EXPECT_NEAR(dose(model, 60, 1000, 100) / ref, 0.930, 0.020);
  EXPECT_NEAR(dose(model, 40, 1000, 100) / ref, 0.878, 0.030);
  EXPECT_NEAR(dose(model, 30, 1000, 100) / ref, 0.842, 0.024);
  EXPECT_NEAR(dose(model, 20, 1000, 100) / ref, 0.790, 0.020);
}

TEST_F(Commissioned, RefittingFromTheMachineFileStaysConverged) {
  const CommissioningResult again = commission(data, model);
  expect_reproduces(again.model);
  EXPECT_NEAR(again.model.gy_per_mu, model.gy_per_mu, 0.01 * model.gy_per_mu);
}

TEST(PhotonBeamModel, OutputAndDepthDoseGrowWithFieldSize) {
  const PhotonBeamParameters m = read_beam_model(kMachine);
  double last_of = 0.0, last_pdd = 0.0;
  for (double f : {30.0, 40.0, 50.0, 100.0, 150.0, 200.0, 300.0}) {
    const double of = dose(m, f, 900, 100) / dose(m, 100, 900, 100);
    const double pdd = model_pdd(m, f, 1000, {100.0})[0];
    EXPECT_GE(of, last_of) << f;
    EXPECT_GE(pdd, last_pdd) << f;
    last_of = of, last_pdd = pdd;
  }
  EXPECT_LT(dose(m, 30, 900, 100) / dose(m, 100, 900, 100), 0.9);
}

TEST(PhotonBeamModel, InverseSquareAlongTheAxisInAir) {
  // With no phantom scatter or attenuation left, dose falls as the inverse square.
  PhotonBeamParameters m = read_beam_model(kMachine);
  m.mu_per_mm = m.scatter_amplitude = m.contamination = 0.0;
  m.buildup_fraction = 0.0;
  const Beam b = square_field(100);
  EXPECT_NEAR(dose_per_mu(m, b, 500, 0, 0, 0) / dose_per_mu(m, b, 1000, 0, 0, 0), 4.0, 1e-9);
}

TEST(PhotonBeamModel, HardCasesStayFinite) {
  const PhotonBeamParameters m = read_beam_model(kMachine);
  Beam b = square_field(100);
  const double open = dose_per_mu(m, b, 1000, 0, 0, 100);
  // A zero-size field and a closed MLC leave only the transmission through the collimator.
  Beam zero = b;
  zero.x1_mm = zero.x2_mm = 0.0;
  const double shut = dose_per_mu(m, zero, 1000, 0, 0, 100);
  EXPECT_GT(shut, 0.0);
  EXPECT_LT(shut, 0.05 * open);
  Beam closed = b;
  closed.mlc.pairs = 2;
  closed.mlc.boundaries_mm = {-50, 0, 50};
  closed.mlc.bank_a_mm = {10, 10};
  closed.mlc.bank_b_mm = {10, 10};
  EXPECT_NEAR(dose_per_mu(m, closed, 1000, 0, 0, 100), shut, 1e-12);
  // An MLC opened to the jaws gives the jaws' dose.
  Beam leaves = b;
  leaves.mlc.pairs = 2;
  leaves.mlc.boundaries_mm = {-60, 0, 60};
  leaves.mlc.bank_a_mm = {-80, -80};
  leaves.mlc.bank_b_mm = {80, 80};
  EXPECT_NEAR(dose_per_mu(m, leaves, 1000, 3, -7, 100), dose_per_mu(m, b, 1000, 3, -7, 100), 1e-12);
  // At or behind the source, and for NaN or infinite inputs: nothing, not NaN.
  EXPECT_EQ(dose_per_mu(m, b, 0.0, 0, 0, 10), 0.0);
  EXPECT_EQ(dose_per_mu(m, b, -5.0, 0, 0, 10), 0.0);
  EXPECT_EQ(dose_per_mu(m, b, 1000, NAN, 0, 10), 0.0);
  EXPECT_EQ(dose_per_mu(m, b, 1000, 0, 0, INFINITY), 0.0);
  EXPECT_TRUE(std::isfinite(dose_per_mu(m, b, 1e-9, 0, 0, 0)));
  EXPECT_TRUE(std::isfinite(dose_per_mu(m, b, 1000, 1e12, 0, 1e6)));
  // Surface and very deep points.
  EXPECT_GT(dose_per_mu(m, b, 1000, 0, 0, 0), 0.0);
  EXPECT_LT(dose_per_mu(m, b, 1000, 0, 0, 5000), 1e-3 * open);
}

TEST(PhotonBeamModel, MachineFileRoundTripAndBadFiles) {
  const PhotonBeamParameters m = read_beam_model(kMachine);
  test::TempDir dir("machine");
  write_beam_model(dir.path / "m.toml", m);
  const PhotonBeamParameters back = read_beam_model(dir.path / "m.toml");
  EXPECT_EQ(back.free(), m.free());
  EXPECT_EQ(back.gy_per_mu, m.gy_per_mu);
  EXPECT_EQ(back.commissioned_from, m.commissioned_from);
  {
    std::ofstream f(dir.path / "bad.toml");
    f << "energy_mv = 6\nmu_per_mm = \"fast\"\n";
  }
  try {
    read_beam_model(dir.path / "bad.toml");
    FAIL() << "a bad machine file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mu_per_mm"), std::string::npos) << e.what();
  }
}

TEST(LongTailKernel, CumulativeFractionFollowsTheExponentialKernel) {
  // Fraction of exp(-r/L)/r within radius R is 1 - exp(-R/L); the Gaussian mixture's is
  // sum w (1 - exp(-R^2 / (2 c^2 L^2))).
  double total = 0.0;
  for (const auto& g : kLongTailKernel) total += g.weight;
  EXPECT_NEAR(total, 1.0, 1e-5);
  for (double x = 0.0; x <= 12.0; x += 0.05) {
    double f = 0.0;
    for (const auto& g : kLongTailKernel)
      f += g.weight * (1.0 - std::exp(-x * x / (2 * g.width * g.width)));
    EXPECT_NEAR(f, 1.0 - std::exp(-x), 0.023) << x;
  }
}

}  // namespace
}  // namespace vista
