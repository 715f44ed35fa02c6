// Issue 13: the vehicle's field in the forward model (METHOD §10) and the continuous manoeuvre.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "magtensor/core/geometry.hpp"
#include "magtensor/scenario/scenario_xml.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {
namespace {

constexpr double kPi = 3.14159265358979323846;
Scenario vehicleScenario() {
  return loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/vehicle.xml");
}

// The readings are §3 of (field without vehicle + vehicle field); the vehicle field is that of
// point dipoles, so its finite-difference gradient equals the analytic one, which is symmetric
// and traceless: field and gradient across the array are one physical field.
TEST(VehicleSimulator, ReadingsCarryAPhysicalVehicleField) {
  Scenario s = vehicleScenario();
  s.noise_nT = 0.0;
  const Simulator sim(s);
  const auto run = sim.run();
  for (std::size_t k = 0; k < run.size(); k += 97) {
    const auto& x = run[k];
    for (int i = 0; i < 4; ++i)
      ASSERT_TRUE(x.sample.raw[i].isApprox(
          sim.responses()[i].measure(x.truth.fields[i] + x.truth.vehicle_fields[i]), 1e-14));
    const Vec3 p = s.sensors[0].position + s.sensors[0].installation_error;
    const Mat3 g = s.vehicle->gradient(p, x.truth.source_ambient, x.truth.source_rates);
    Mat3 fd;
    const double h = 1e-5;
    for (int c = 0; c < 3; ++c) {
      const Vec3 dp = h * Vec3::Unit(c);
      fd.col(c) = (s.vehicle->field(p + dp, x.truth.source_ambient, x.truth.source_rates) -
                   s.vehicle->field(p - dp, x.truth.source_ambient, x.truth.source_rates)) / (2 * h);
    }
    ASSERT_LE((fd - g).norm(), 1e-6 * g.norm()) << k;
    ASSERT_LE((g - g.transpose()).norm(), 1e-12 * g.norm());
    ASSERT_LE(std::abs(g.trace()), 1e-12 * g.norm());
    ASSERT_TRUE(x.truth.vehicle_fields[0].isApprox(
        s.vehicle->field(p, x.truth.source_ambient, x.truth.source_rates), 1e-14));
  }
}

// The ambient rate used by the eddy moments is the time derivative of the body-frame ambient
// field: it matches the central difference of consecutive samples to O(Δt²).
TEST(VehicleSimulator, AmbientRateIsTheDerivativeOfTheBodyFrameField) {
  const Scenario s = vehicleScenario();
  const auto run = Simulator(s).run();
  const double dt = 1.0 / s.sample_rate_hz;
  double worst = 0.0, peak = 0.0;
  for (std::size_t k = 1; k + 1 < s.segment("manoeuvre").samples; ++k) {
    const Vec3 fd = (run[k + 1].truth.source_ambient[0] - run[k - 1].truth.source_ambient[0]) / (2 * dt);
    worst = std::max(worst, (fd - run[k].truth.source_rates[0]).norm());
    peak = std::max(peak, run[k].truth.source_rates[0].norm());
  }
  EXPECT_GT(peak, 5000.0);  // nT/s: 10 deg/s turns in a 50 000 nT field
  EXPECT_LT(worst, 2e-3 * peak);
}

// The random uniform-field manoeuvre holds its attitudes: no rate, no eddy field; a scenario
// without a vehicle has no vehicle field at all.
TEST(VehicleSimulator, NoRateWithoutContinuousMotionAndNoFieldWithoutVehicle) {
  const Scenario paper = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml");
  for (const auto& x : Simulator(paper).run()) {
    for (const auto& v : x.truth.vehicle_fields) ASSERT_EQ(v, Vec3::Zero());
    ASSERT_TRUE(x.truth.source_rates.empty());
  }
  Scenario s = paper;
  s.vehicle = vehicleScenario().vehicle;
  const auto run = Simulator(s).run();
  for (std::size_t k = 0; k < s.segment("manoeuvre").samples; ++k)
    for (const auto& r : run[k].truth.source_rates) ASSERT_EQ(r, Vec3::Zero());
}

// <vehicle response="uniform"> (the attribution experiment of METHOD §10): for sensor i every
// source responds to the ambient field at sensor i, which is what a per-sensor uniform-field
// calibration absorbs. Far from the target (the calibration manoeuvre, 3 km away) the readings
// equal the physical ones to far below the noise; near it they differ by the response to the
// non-uniform part of the target's field; with the field the sensor sees made uniform the
// affine correction with the vehicle's A_i, o_i restores the field without the vehicle
// (noise-free, eddy terms zeroed: the eddy terms' uniform part needs the filter).
TEST(VehicleSimulator, UniformResponseRemovesOnlyTheNonUniformReRadiation) {
  const std::string text = [] {
    std::FILE* f = std::fopen(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/vehicle.xml", "r");
    std::string t;
    for (int c; f && (c = std::fgetc(f)) != EOF;) t += static_cast<char>(c);
    if (f) std::fclose(f);
    return t;
  }();
  std::string uniform_text = text;
  uniform_text.replace(uniform_text.find("<vehicle>"), 9, "<vehicle response=\"uniform\">");
  Scenario s = vehicleScenario(), u = parseScenarioXml(uniform_text, "vehicle.xml");
  ASSERT_TRUE(s.vehicle->responds_at_sources);
  ASSERT_FALSE(u.vehicle->responds_at_sources);
  s.noise_nT = u.noise_nT = 0.0;
  for (auto* sc : {&s, &u})
    for (auto& src : sc->vehicle->sources) src.eddy.setZero();
  const auto a = Simulator(s).run(), b = Simulator(u).run();
  ASSERT_EQ(a.size(), b.size());
  const std::size_t manoeuvre = s.segment("manoeuvre").samples;
  double far = 0.0, near = 0.0, restored = 0.0, restored_physical = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto& ta = a[k].truth;
    const auto& tb = b[k].truth;
    ASSERT_EQ(ta.gradient_ideal, tb.gradient_ideal);
    double d = 0.0;
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(ta.fields[i], tb.fields[i]);
      d = std::max(d, (ta.vehicle_fields[i] - tb.vehicle_fields[i]).norm());
      // Vehicle field seen by a uniform-field calibration: b_i + P_i B_i with B_i the ambient
      // field at the sensor; the response="uniform" field is exactly that.
      const Vec3 p = s.sensors[i].position + s.sensors[i].installation_error;
      Vec3 affine = Vec3::Zero();
      const Vec3 ambient_i = b[k].sample.pose.vectorToBody(
          u.environment.field(b[k].sample.pose.toWorld(p)));
      for (const auto& src : u.vehicle->sources)
        affine += dipoleField(Dipole{src.position, src.permanent + src.induced * ambient_i}, p);
      restored = std::max(restored, (tb.vehicle_fields[i] - affine).norm());
      restored_physical = std::max(restored_physical, (ta.vehicle_fields[i] - affine).norm());
    }
    (k < manoeuvre ? far : near) = std::max(k < manoeuvre ? far : near, d);
  }
  std::printf("response to the non-uniform part of the target's field: max %.3g nT on the "
              "manoeuvre, %.3g nT on the survey; uniform response minus affine model %.3g nT\n",
              far, near, restored);
  EXPECT_LT(far, 1e-4);  // nT: the 0.1 nT noise is 1000x larger
  EXPECT_GT(near, 0.1);
  EXPECT_LT(restored, 1e-9);
  EXPECT_GT(restored_physical, 0.1);
}

// Sizes the issue asks for: a few hundred nT at the sensors, 100-300 nT/m of vehicle gradient
// across the array, several nT of eddy field during 10 deg/s turns (printed for METHOD §10).
TEST(VehicleSimulator, ShippedVehicleHasTheRequestedSize) {
  Scenario s = vehicleScenario();
  s.noise_nT = 0.0;
  const Tetrahedron geo(s.nominalPositions());
  const auto run = Simulator(s).run();
  double field_max = 0, grad_rms = 0, grad_max = 0, eddy_max = 0, eddy_grad_max = 0;
  std::size_t n = 0;
  const std::size_t manoeuvre = s.segment("manoeuvre").samples;
  for (std::size_t k = 0; k < manoeuvre; ++k) {
    const auto& t = run[k].truth;
    for (const auto& v : t.vehicle_fields) field_max = std::max(field_max, v.norm());
    const double g = geo.gradient(t.vehicle_fields).norm();
    grad_rms += g * g;
    grad_max = std::max(grad_max, g);
    ++n;
    // Eddy part alone: the same sources with only their eddy moments.
    Vehicle eddy = *s.vehicle;
    for (auto& src : eddy.sources) {
      src.permanent.setZero();
      src.induced.setZero();
    }
    SensorVectors e;
    for (int i = 0; i < 4; ++i)
      e[i] = eddy.field(s.sensors[i].position + s.sensors[i].installation_error, t.source_ambient, t.source_rates);
    for (const auto& v : e) eddy_max = std::max(eddy_max, v.norm());
    eddy_grad_max = std::max(eddy_grad_max, geo.gradient(e).norm());
  }
  grad_rms = std::sqrt(grad_rms / static_cast<double>(n));
  std::printf("vehicle field at the sensors: max %.1f nT; vehicle gradient |G|_F RMS %.1f, max %.1f nT/m; "
              "eddy field max %.2f nT, eddy gradient max %.2f nT/m\n",
              field_max, grad_rms, grad_max, eddy_max, eddy_grad_max);
  EXPECT_GT(field_max, 100.0);
  EXPECT_LT(field_max, 1000.0);
  EXPECT_GT(grad_rms, 100.0);
  EXPECT_LT(grad_rms, 300.0);
  EXPECT_GT(eddy_max, 2.0);
  EXPECT_LT(eddy_max, 20.0);
}

}  // namespace
}  // namespace magtensor
