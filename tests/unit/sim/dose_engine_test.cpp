// The dose engine on grids: agreement with the water-phantom model, radiological depth through
// a lung slab, incremental updates, switchable effects, and the hard geometric cases.
#include "sim/dose/dose_engine.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "io/beam_model_file.h"
#include "sim/dose/electron_density.h"
#include "sim/dose/photon_beam_model.h"

namespace vista {
namespace {

const std::filesystem::path kMachine =
    std::filesystem::path(VISTA_SOURCE_DIR) / "sim/dose/machines/elekta_6mv.toml";

// A water cube of side n * spacing centred on the origin, with `hu(p)` inside.
ScalarVolume phantom(int n, double spacing, double (*hu)(const glm::dvec3&)) {
  ScalarVolume v;
  v.geometry.dims = glm::ivec3(n);
  v.geometry.spacing = glm::dvec3(spacing);
  v.geometry.origin = glm::dvec3(-0.5 * spacing * (n - 1));
  std::vector<float> f(size_t(n) * n * n);
  size_t k = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) f[k++] = float(hu(v.geometry.patient_from_index({x, y, z})));
  v.voxels = std::move(f);
  return v;
}

double water(const glm::dvec3&) {
  return 0.0;
}
// A lung slab (-700 HU) from 47 to 147 mm below the anterior surface at y = -147.
double lung_slab(const glm::dvec3& p) {
  return (p.y > -100.0 && p.y < 0.0) ? -700.0 : 0.0;
}
double air(const glm::dvec3&) {
  return -1000.0;
}

Beam anterior(double side) {
  Beam b = square_field(side);
  b.gantry_deg = 0.0;  // from anterior: the axis runs along +y (posterior)
  return b;
}

double at(const DoseEngine& e, const std::vector<float>& d, const glm::dvec3& p) {
  const glm::dvec3 ijk = glm::round(e.grid().index_from_patient(p));
  const glm::ivec3 n = e.grid().dims;
  return d[size_t(ijk.x) + size_t(n.x) * (size_t(ijk.y) + size_t(n.y) * size_t(ijk.z))];
}

class Engine : public ::testing::Test {
 protected:
  PhotonBeamParameters model = read_beam_model(kMachine);
};

TEST_F(Engine, WaterPhantomAgreesWithTheModel) {
  // A water cube of 43 voxels of 7 mm; the CT is known between its outer voxel centres, so
  // the anterior surface lies at y = -147: SSD 853 for the isocentre at the centre.
  const ScalarVolume ct = phantom(43, 7.0, water);
  GridGeometry g = ct.geometry;
  DoseEngine e(model, ct, g);
  Beam b = anterior(100);
  b.weight = 100;
  e.set_beams({b});
  const double surface = -147.0;
  for (double y : {-140.0, -105.0, -70.0, 0.0, 70.0, 140.0})
    for (double x : {0.0, 35.0, 63.0}) {
      const double depth = y - surface;
      const double got = at(e, e.total(), {x, y, 0.0});
      if (depth < 20.0) {
        // In the build-up region the dose climbs 3 % per mm: within the depth table's 1 mm.
        const double lo = 100 * water_dose_per_mu(model, b, 1000.0 + surface, depth - 1.0, x, 0.0);
        const double hi = 100 * water_dose_per_mu(model, b, 1000.0 + surface, depth + 1.0, x, 0.0);
        EXPECT_GE(got, std::min(lo, hi)) << x << " " << y;
        EXPECT_LE(got, std::max(lo, hi)) << x << " " << y;
        continue;
      }
      const double expected = 100 * water_dose_per_mu(model, b, 1000.0 + surface, depth, x, 0.0);
      EXPECT_NEAR(got, expected, 0.01 * expected) << x << " " << y;
    }
}

TEST_F(Engine, DoseBeyondALungSlabRisesAsRadiologicalDepthPredicts) {
  const ScalarVolume ct = phantom(43, 7.0, lung_slab);
  DoseEngineSettings hetero, homogeneous;
  homogeneous.effects.heterogeneity = false;
  DoseEngine e(model, ct, ct.geometry, hetero), w(model, ct, ct.geometry, homogeneous);
  const Beam b = anterior(100);
  e.set_beams({b});
  w.set_beams({b});
  const glm::dvec3 p(0.0, 56.0, 0.0);  // below the slab
  const double geometric = 56.0 - (-147.0);
  const double rad = geometric - 100.0 * (1.0 - electron_density(-700.0));
  EXPECT_NEAR(e.radiological_depth(0, p), rad, 2.5);  // sampling at the slab's faces
  EXPECT_NEAR(w.radiological_depth(0, p), geometric, 1.5);
  const double ratio = at(e, e.beam_dose_per_mu(0), p) / at(w, w.beam_dose_per_mu(0), p);
  const double z = 1000.0 + 56.0;
  const double predicted = dose_per_mu(model, b, z, 0, 0, e.radiological_depth(0, p)) /
                           dose_per_mu(model, b, z, 0, 0, w.radiological_depth(0, p));
  EXPECT_GT(ratio, 1.15);
  EXPECT_NEAR(ratio, predicted, 0.01 * predicted);
}

TEST_F(Engine, OnlyWhatChangedIsRecomputed) {
  const ScalarVolume ct = phantom(21, 14.0, water);
  DoseEngine e(model, ct, ct.geometry);
  Beam a = anterior(80), b = anterior(60), c = anterior(100);
  b.gantry_deg = 90;
  c.gantry_deg = 270;
  a.weight = 50, b.weight = 30, c.weight = 20;
  e.set_beams({a, b, c});
  EXPECT_EQ(e.beam_computations(), 3);
  e.set_beams({a, b, c});
  EXPECT_EQ(e.beam_computations(), 3);
  b.gantry_deg = 100;
  e.edit_beam(1, b);
  EXPECT_EQ(e.beam_computations(), 4);
  const std::vector<float> before = e.total();
  e.set_weight(2, 40);  // doubled
  EXPECT_EQ(e.beam_computations(), 4);
  for (size_t n = 0; n < before.size(); n += 97)
    EXPECT_NEAR(e.total()[n], before[n] + 20 * e.beam_dose_per_mu(2)[n], 1e-6 + 1e-5 * before[n]);
}

TEST_F(Engine, AnApertureEditReusesTheDepthTableAndMatchesAFreshEngine) {
  const ScalarVolume ct = phantom(21, 14.0, lung_slab);
  DoseEngine e(model, ct, ct.geometry);
  Beam a = anterior(80);
  a.weight = 100;
  e.set_beams({a});
  EXPECT_EQ(e.depth_tables_traced(), 1);
  a.x2_mm = 30.0;  // narrower on two sides; the widest jaw, and so the table, unchanged
  a.y1_mm = -25.0;
  e.edit_beam(0, a);
  EXPECT_EQ(e.depth_tables_traced(), 1);
  EXPECT_EQ(e.beam_computations(), 2);
  DoseEngine fresh(model, ct, ct.geometry);
  fresh.set_beams({a});
  EXPECT_EQ(e.total(), fresh.total());  // the same table, so the same dose to the bit
  a.gantry_deg = 10.0;                  // the source moved: traced again
  e.edit_beam(0, a);
  EXPECT_EQ(e.depth_tables_traced(), 2);
}

TEST_F(Engine, ScatterOffLeavesThePrimaryOnly) {
  const ScalarVolume ct = phantom(21, 14.0, water);
  DoseEngineSettings s;
  s.effects.scatter = false;
  DoseEngine full(model, ct, ct.geometry), primary(model, ct, ct.geometry, s);
  full.set_beams({anterior(100)});
  primary.set_beams({anterior(100)});
  const glm::dvec3 p(0, 0, 0);
  PhotonBeamParameters no_scatter = model;
  no_scatter.scatter_amplitude = 0.0;
  const double d = primary.radiological_depth(0, p);
  EXPECT_NEAR(at(primary, primary.total(), p),
              dose_per_mu(no_scatter, anterior(100), 1000, 0, 0, d), 1e-6);
  EXPECT_LT(at(primary, primary.total(), p), 0.9 * at(full, full.total(), p));
}

TEST_F(Engine, RotationsOfNinetyAndOneEightyDegreesKeepASquareFieldsDose) {
  // The commissioned source is sharper along the jaws than along the MLC, so a collimator
  // turned 90 degrees swaps the penumbrae; with equal source widths it must change nothing.
  const ScalarVolume ct = phantom(21, 14.0, water);
  PhotonBeamParameters round = model;
  round.source_sigma_y_mm = round.source_sigma_x_mm;
  DoseEngine e(round, ct, ct.geometry);
  Beam straight = anterior(80), collimated = straight, couched = straight;
  collimated.collimator_deg = 90;
  couched.couch_deg = 180;
  e.set_beams({straight, collimated, couched});
  const glm::ivec3 n = ct.geometry.dims;
  double worst = 0.0, peak = 0.0;
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const size_t a = size_t(i) + size_t(n.x) * (size_t(j) + size_t(n.y) * size_t(k));
        // The couch turned 180 degrees mirrors the patient in x and z about the isocentre.
        const size_t m =
            size_t(n.x - 1 - i) + size_t(n.x) * (size_t(j) + size_t(n.y) * size_t(n.z - 1 - k));
        const double d0 = e.beam_dose_per_mu(0)[a];
        peak = std::max(peak, d0);
        worst = std::max({worst, std::abs(e.beam_dose_per_mu(1)[a] - d0),
                          std::abs(e.beam_dose_per_mu(2)[m] - d0)});
      }
  EXPECT_LT(worst, 1e-3 * peak);
}

TEST_F(Engine, HardCasesStayFinite) {
  // Air only; a beam grazing the phantom's side; a grid holding the source itself; a closed
  // field; rays exactly along grid planes (gantry 0 on an axis-aligned grid).
  const ScalarVolume empty = phantom(11, 20.0, air);
  const ScalarVolume cube = phantom(21, 14.0, water);
  Beam graze = anterior(40);
  graze.isocentre = {147.0, 0.0, 0.0};  // the field's centre on the phantom's side face
  Beam closed = anterior(100);
  closed.x1_mm = closed.x2_mm = 0.0;
  GridGeometry around_source = cube.geometry;
  around_source.origin = {-140, -1140, -140};  // spans y = -1140 .. -860: the source at -1000
  for (const auto& [ct, grid, beam] :
       {std::tuple{empty, empty.geometry, anterior(100)}, std::tuple{cube, cube.geometry, graze},
        std::tuple{cube, around_source, anterior(100)}, std::tuple{cube, cube.geometry, closed}}) {
    DoseEngine e(model, ct, grid);
    e.set_beams({beam});
    for (float v : e.total()) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
  }
  // Left-right symmetry for rays along the grid planes.
  DoseEngine e(model, cube, cube.geometry);
  e.set_beams({anterior(100)});
  for (double x : {14.0, 42.0, 70.0})
    EXPECT_NEAR(at(e, e.total(), {x, 0, 0}), at(e, e.total(), {-x, 0, 0}), 1e-6);
}

TEST_F(Engine, TabulatedAperturesAgreeWithTheClosedForm) {
  // An MLC field with an irregular opening, off-axis, on a lung slab: the per-beam tables
  // against the per-voxel erf sums.
  const ScalarVolume ct = phantom(29, 10.0, lung_slab);
  DoseEngineSettings exact;
  exact.tabulate_apertures = false;
  DoseEngine fast(model, ct, ct.geometry), slow(model, ct, ct.geometry, exact);
  Beam b = anterior(120);
  b.collimator_deg = 15;
  b.mlc.pairs = 12;
  for (int p = 0; p <= 12; ++p) b.mlc.boundaries_mm[size_t(p)] = -60.0 + 10.0 * p;
  for (int p = 0; p < 12; ++p) {
    b.mlc.bank_a_mm[size_t(p)] = -50.0 + 4.0 * std::abs(p - 6);
    b.mlc.bank_b_mm[size_t(p)] = p == 3 ? b.mlc.bank_a_mm[size_t(p)] : 30.0 + 2.0 * p;
  }
  fast.set_beams({b});
  slow.set_beams({b});
  double peak = 0.0, worst = 0.0;
  for (size_t n = 0; n < fast.total().size(); ++n) {
    peak = std::max(peak, double(slow.total()[n]));
    worst = std::max(worst, std::abs(double(fast.total()[n]) - slow.total()[n]));
  }
  EXPECT_LT(worst, 0.005 * peak) << worst << " of " << peak;
}

TEST_F(Engine, ABeamOfAnotherEnergyIsRefusedNotMiscomputed) {
  const ScalarVolume ct = phantom(11, 20.0, water);
  DoseEngine e(model, ct, ct.geometry);
  Beam six = anterior(100), ten = anterior(100);
  ten.name = "boost";
  ten.energy_mv = 10.0;
  e.set_beams({six});
  const std::vector<float> before = e.total();
  EXPECT_THROW(e.set_beams({six, ten}), InputError);
  EXPECT_THROW(e.edit_beam(0, ten), InputError);
  EXPECT_EQ(e.beams(), 1u);
  EXPECT_EQ(e.total(), before);  // nothing computed or lost
  EXPECT_NE(e.cannot_compute(ten).find("'boost' is 10 MV; the machine files are for 6 MV"),
            std::string::npos);
}

TEST_F(Engine, EachBeamIsComputedWithItsEnergysMachineFile) {
  // A second machine file (here the 6 MV one made more penetrating and relabelled: the
  // mechanism, not a commissioned 10 MV beam) serves the 10 MV beam only.
  PhotonBeamParameters ten_mv = model;
  ten_mv.energy_mv = 10.0;
  ten_mv.mu_per_mm *= 0.7;
  const ScalarVolume ct = phantom(15, 16.0, water);
  Beam a = anterior(80), b = anterior(80);
  a.weight = b.weight = 100;
  b.gantry_deg = 90;
  b.energy_mv = 10.0;
  DoseEngine both({model, ten_mv}, ct, ct.geometry);
  both.set_beams({a, b});
  DoseEngine six_only(model, ct, ct.geometry), ten_only(ten_mv, ct, ct.geometry);
  six_only.set_beams({a});
  ten_only.set_beams({b});
  for (size_t n = 0; n < both.total().size(); n += 7)
    EXPECT_NEAR(both.total()[n], six_only.total()[n] + ten_only.total()[n],
                1e-6f + 1e-5f * both.total()[n]);
}

TEST_F(Engine, VectorKernelAgreesWithTheScalarLoop) {
  // Lung slab, an off-axis MLC-like field, oblique gantry, rows along both grid axes.
  const ScalarVolume ct = phantom(29, 10.0, lung_slab);
  for (double gantry : {0.0, 35.0, 90.0}) {
    Beam b = anterior(90);
    b.gantry_deg = gantry;
    b.x1_mm = -20.0;
    b.weight = 100;
    DoseEngineSettings vec, scalar;
    scalar.vector_kernel = false;
    DoseEngine a(model, ct, ct.geometry, vec), c(model, ct, ct.geometry, scalar);
    a.set_beams({b});
    c.set_beams({b});
    const float top = *std::max_element(c.total().begin(), c.total().end());
    for (size_t n = 0; n < c.total().size(); ++n)
      ASSERT_NEAR(a.total()[n], c.total()[n], 1e-4f * top) << "gantry " << gantry << " voxel " << n;
  }
}

TEST(ElectronDensity, TableEndsAndNaN) {
  EXPECT_EQ(electron_density(-1024), 0.0);
  EXPECT_EQ(electron_density(0), 1.0);
  EXPECT_NEAR(electron_density(-700), 0.30, 1e-12);
  EXPECT_EQ(electron_density(5000), 2.5);
  EXPECT_EQ(electron_density(NAN), 0.0);
}

}  // namespace
}  // namespace vista
