// Issue 13 (METHOD §10): what a per-sensor affine calibration absorbs of the vehicle's field,
// and the eddy method's recovery of known vehicle and eddy parameters from noise-free data.
#include <gtest/gtest.h>

#include <cstdio>

#include "magtensor/core/dipole.hpp"
#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/identification/eddy.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

Scenario vehicleScenario() { return loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/vehicle.xml"); }

// Noise-free, target-free: the manoeuvre's field is exactly the Earth field.
Scenario clean(bool with_eddy) {
  Scenario s = vehicleScenario();
  s.noise_nT = 0.0;
  s.environment.dipoles.clear();
  if (!with_eddy)
    for (auto& src : s.vehicle->sources) src.eddy.setZero();
  return s;
}

template <typename A, typename B>
double relativeError(const A& a, const B& b) { return (a - b).norm() / b.norm(); }

// The per-sensor equivalent of the vehicle (§10): with D_is the dipole matrix from source s to
// sensor i (field = D m), b_i = Σ D_is m_s, P_i = Σ D_is χ_s, Q_i = Σ D_is ε_s; the reading is
// B'_i = M_i ((I + P_i) u + b_i + Q_i u̇) + c_i, so the exact correction is
// A_i = (M_i (I + P_i))⁻¹, o_i = M_i b_i + c_i, and the eddy term E_i = (I + P_i)⁻¹ Q_i.
struct Equivalent {
  std::array<Mat3, 4> A, E;
  SensorVectors o;
};
Equivalent equivalent(const Scenario& s) {
  const Simulator sim(s);
  Equivalent eq;
  for (int i = 0; i < 4; ++i) {
    const Vec3 x = s.sensors[i].position + s.sensors[i].installation_error;
    Mat3 P = Mat3::Zero(), Q = Mat3::Zero();
    Vec3 b = Vec3::Zero();
    for (const auto& src : s.vehicle->sources) {
      Mat3 D;
      for (int c = 0; c < 3; ++c) D.col(c) = dipoleField(Dipole{src.position, Vec3::Unit(c)}, x);
      P += D * src.induced;
      Q += D * src.eddy;
      b += D * src.permanent;
    }
    const SensorResponse& r = sim.responses()[i];
    eq.A[i] = (r.M * (Mat3::Identity() + P)).inverse();
    eq.o[i] = r.M * b + r.c;
    eq.E[i] = (Mat3::Identity() + P).inverse() * Q;
  }
  return eq;
}

// Ask 2: a uniform-field manoeuvre cannot tell the vehicle's permanent field from an offset, or
// its induced field from a scale/alignment error: the affine sensor-level calibration absorbs
// both exactly.
TEST(VehicleCalibration, AffineSensorLevelAbsorbsPermanentAndInducedExactly) {
  const Scenario s = clean(false);
  const auto run = Simulator(s).run();
  const Calibration cal = calibrationFor("sensor-level", s, run);
  const Equivalent eq = equivalent(s);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(relativeError(cal.sensors[i].M, eq.A[i]), 1e-6) << "sensor " << i + 1;
    EXPECT_LT(relativeError(cal.sensors[i].offset, eq.o[i]), 1e-6) << "sensor " << i + 1;
  }
  EXPECT_LT(cal.residual_rms, 1e-6);
}

// ... and measures what it leaves once the vehicle also has eddy currents.
TEST(VehicleCalibration, AffineSensorLevelLeavesTheEddyField) {
  const Scenario s = clean(true);
  const auto run = Simulator(s).run();
  const Calibration cal = calibrationFor("sensor-level", s, run);
  const Tetrahedron geo(s.nominalPositions());
  double sum = 0.0;
  const std::size_t n = s.segment("manoeuvre").samples;
  for (std::size_t k = 0; k < n; ++k)
    sum += (compensatedTensor(cal, geo, run[k].sample.raw) - run[k].truth.gradient_ideal).squaredNorm();
  const double rms = std::sqrt(sum / static_cast<double>(n));
  std::printf("sensor-level with eddy fields, noise-free: vector misfit %.4f nT, tensor RMS on the "
              "manoeuvre %.4f nT/m\n", cal.residual_rms, rms);
  EXPECT_GT(cal.residual_rms, 0.1);
  EXPECT_GT(rms, 0.5);
}

// Ask 3/6: the eddy method recovers the equivalent affine and eddy parameters of a known vehicle
// from noise-free data to 1e-6 relative, and then compensates the manoeuvre to rounding.
TEST(VehicleCalibration, EddyMethodRecoversVehicleAndEddyParameters) {
  const Scenario s = clean(true);
  const auto run = Simulator(s).run();
  const Calibration cal = calibrationFor("sensor-level-eddy", s, run);
  ASSERT_TRUE(cal.hasEddy());
  EXPECT_EQ(cal.rank, 84);
  EXPECT_EQ(cal.parameter_count, 84);
  EXPECT_DOUBLE_EQ(cal.eddy_sample_period_s, 0.1);
  const Equivalent eq = equivalent(s);
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE("sensor " + std::to_string(i + 1));
    EXPECT_LT(relativeError(cal.sensors[i].M, eq.A[i]), 1e-6);
    EXPECT_LT(relativeError(cal.sensors[i].offset, eq.o[i]), 1e-6);
    EXPECT_LT(relativeError(cal.eddy[i], eq.E[i]), 1e-6);
  }
  // Streamed compensation with the data-derived rate: the tensor error on the manoeuvre.
  const Tetrahedron geo(s.nominalPositions());
  EddyFilter filter;
  double worst = 0.0;
  for (std::size_t k = 0; k < s.segment("manoeuvre").samples; ++k) {
    const Mat3 g = compensatedTensor(cal, geo, run[k].sample.raw, filter, run[k].sample.sequence);
    if (k >= 4) worst = std::max(worst, (g - run[k].truth.gradient_ideal).norm());
  }
  std::printf("eddy method, noise-free manoeuvre: largest tensor error %.3g nT/m\n", worst);
  EXPECT_LT(worst, 5e-3);  // nT/m, against 0.85 nT/m of noise floor
}

TEST(VehicleCalibration, EddyMethodRefusesHeldRandomAttitudes) {
  const Scenario paper = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml");
  const MethodEvaluation e = evaluateMethod("sensor-level-eddy", paper, Simulator(paper).run());
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.error.find("continuous manoeuvre"), std::string::npos) << e.error;
  IdentificationInput in = identificationInput(vehicleScenario(), Simulator(clean(true)).run());
  in.sample_period_s = 0.0;
  try {
    identify("sensor-level-eddy", in);
    ADD_FAILURE() << "accepted a manoeuvre without sample period";
  } catch (const IdentificationError& err) {
    EXPECT_NE(std::string(err.what()).find("sample period"), std::string::npos) << err.what();
  }
}

// Calibration without eddy terms through the stateful overload = the stateless one (so no
// existing figure moves); the stateless overload refuses a calibration with eddy terms.
TEST(VehicleCalibration, StatefulCompensationEqualsStatelessWithoutEddyTerms) {
  const Scenario s = vehicleScenario();
  const auto run = Simulator(s).run();
  const Calibration cal = calibrationFor("sensor-level", s, run);
  const Tetrahedron geo(s.nominalPositions());
  EddyFilter filter;
  for (std::size_t k = 0; k < 200; ++k)
    ASSERT_EQ(compensatedTensor(cal, geo, run[k].sample.raw, filter, k), compensatedTensor(cal, geo, run[k].sample.raw));
  Calibration eddy = cal;
  eddy.eddy_sample_period_s = 0.1;
  EXPECT_THROW(compensatedTensor(eddy, geo, run[0].sample.raw), std::invalid_argument);
}

// How each manoeuvre kind excites each term (METHOD §10), measured with the Cramér–Rao
// standard deviations of the eddy method's parameters (noise 0.1 nT, same length).
TEST(VehicleCalibration, ManoeuvreKindsExciteTheTermsDifferently) {
  struct Variant {
    const char* name;
    double heading_amplitude_deg, pitch_deg, roll_deg;
    bool identifiable;
  };
  const Variant variants[] = {
      {"shipped: heading sweep +/-180 deg, pitch and roll +/-20 deg", 180, 20, 20, true},
      {"heading sweep only (level)", 180, 0, 0, false},
      {"pitch and roll +/-20 deg at a fixed heading", 0, 20, 20, true},
  };
  const Scenario base = vehicleScenario();
  double shipped_e = 0.0, shipped_a = 0.0;
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    Scenario s = base;
    for (auto& seg : s.segments)
      if (auto* m = std::get_if<ContinuousManoeuvre>(&seg.path)) {
        m->heading_amplitude = v.heading_amplitude_deg * M_PI / 180.0;
        m->pitch_amplitude = v.pitch_deg * M_PI / 180.0;
        m->roll_amplitude = v.roll_deg * M_PI / 180.0;
      }
    const auto run = Simulator(s).run();
    const MethodEvaluation e = evaluateMethod("sensor-level-eddy", s, run);
    if (!v.identifiable) {
      EXPECT_FALSE(e.ok);
      std::printf("%-60s refused: %s\n", v.name, e.error.c_str());
      continue;
    }
    ASSERT_TRUE(e.ok) << e.error;
    ASSERT_TRUE(e.floor.has_value());
    // Largest predicted std of an A entry (dimensionless) and of an E entry (s), sensor 2.
    double a = 0.0, ed = 0.0;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 7; ++k) {
        const double sd = e.floor->parameter_std[static_cast<std::size_t>(21 + 7 * r + k)];
        if (k < 3) a = std::max(a, sd);
        if (k >= 4) ed = std::max(ed, sd);
      }
    std::printf("%-60s std(A) <= %.2e, std(E) <= %.2e s, rms after %.3f nT/m, floor %.3f nT/m\n", v.name, a, ed,
                e.score.after.total, e.floor->floor_nT_per_m);
    if (shipped_e == 0.0) {
      shipped_e = ed;
      shipped_a = a;
    } else {
      EXPECT_GT(a, 2.0 * shipped_a);  // the field covers only a cap: A is worse determined
    }
  }
  EXPECT_GT(shipped_e, 0.0);
}

}  // namespace
}  // namespace magtensor

namespace magtensor {
namespace {

// METHOD §10: on the survey past the target (noise-free, eddy zeroed) the exact affine
// correction (A_i, o_i of the vehicle's equivalent) leaves the hull's response to the
// non-uniform part of the target's field; correctReRadiation with the vehicle's own model
// removes most of it (first order; the rest is ~|p_s − r_i|/r), with a range model drawn at
// 20 % / 0.1 m still most of it, and it changes nothing where the field is uniform.
TEST(VehicleReRadiation, FirstOrderCorrectionFromAVehicleModelRemovesMostOfIt) {
  Scenario s = vehicleScenario();
  s.noise_nT = 0.0;
  for (auto& src : s.vehicle->sources) src.eddy.setZero();
  const auto run = Simulator(s).run();
  const Equivalent eq = equivalent(s);
  const Tetrahedron geo(s.nominalPositions());
  const RangeModel exact = simulatedRangeModel(*s.vehicle, 0.0, 0.0, 1);
  const RangeModel range = simulatedRangeModel(*s.vehicle, 0.2, 0.1, 1);
  ASSERT_EQ(exact.induced[0], s.vehicle->sources[0].induced);
  ASSERT_NE(range.induced[0], s.vehicle->sources[0].induced);
  const std::size_t manoeuvre = s.segment("manoeuvre").samples;
  double before = 0, after_exact = 0, after_range = 0, uniform_change = 0;
  for (std::size_t k = 0; k < run.size(); ++k) {
    SensorVectors b;
    for (int i = 0; i < 4; ++i) b[i] = eq.A[i] * (run[k].sample.raw[i] - eq.o[i]);
    const SensorVectors ce = correctReRadiation(exact, geo, b), cr = correctReRadiation(range, geo, b);
    for (int i = 0; i < 4; ++i) {
      const Vec3& truth = run[k].truth.fields[i];
      if (k < manoeuvre) {  // uniform field: the correction is (nearly) nothing
        uniform_change = std::max(uniform_change, (ce[i] - b[i]).norm());
        continue;
      }
      before = std::max(before, (b[i] - truth).norm());
      after_exact = std::max(after_exact, (ce[i] - truth).norm());
      after_range = std::max(after_range, (cr[i] - truth).norm());
    }
  }
  std::printf("re-radiation left by the affine correction: max %.3f nT; after the first-order "
              "correction with the vehicle's model %.3f nT, with a range model (20 %%, 0.1 m) %.3f nT; "
              "change on the manoeuvre %.2g nT\n", before, after_exact, after_range, uniform_change);
  EXPECT_GT(before, 0.5);
  EXPECT_LT(after_exact, 0.25 * before);
  EXPECT_LT(after_range, 0.5 * before);
  EXPECT_LT(uniform_change, 1e-3);
}

}  // namespace
}  // namespace magtensor
