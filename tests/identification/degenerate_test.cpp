// Data that cannot determine a method ends with a clear error naming what is missing (issue 3).
#include <gtest/gtest.h>

#include <limits>

#include "magtensor/identification/bounds.hpp"
#include "magtensor/identification/identify.hpp"
#include "test_support.hpp"

namespace magtensor::test {
namespace {

// Runs identify and returns the IdentificationError message ("" if none was thrown).
std::string errorOf(const std::string& method, const IdentificationInput& in) {
  try {
    identify(method, in);
  } catch (const IdentificationError& e) {
    return e.what();
  }
  return "";
}

class Degenerate : public ::testing::Test {
 protected:
  Degenerate() : rng(77), array(rightAngle(1.0), rng, paperRanges()), in(manoeuvreInput(array, rng, 30)) {
    for (int s = 0; s < 20; ++s)
      in.target_window.push_back(array.readUniform(Vec3(rng.uniform(-4e4, 4e4), rng.uniform(-4e4, 4e4), rng.uniform(2e4, 5e4))));
  }
  Random rng;
  Array array;
  IdentificationInput in;
};

const std::vector<std::string> kManoeuvreMethods = {"uniform-field", "joint", "sensor-level", "reference-magnetometer"};
const std::vector<std::string> kWindowMethods = {"seed-constraints", "ga"};

TEST_F(Degenerate, NoManoeuvre) {
  in.manoeuvre.clear();
  in.manoeuvre_attitude.clear();
  for (const auto& m : kManoeuvreMethods) {
    const std::string msg = errorOf(m, in);
    EXPECT_NE(msg.find("no manoeuvre samples"), std::string::npos) << m << ": " << msg;
    EXPECT_NE(msg.find(m), std::string::npos) << msg;
  }
}

TEST_F(Degenerate, TooFewSamples) {
  IdentificationInput few = in;
  few.manoeuvre.resize(3);
  few.manoeuvre_attitude.resize(3);
  for (const auto& m : kManoeuvreMethods) {
    const std::string msg = errorOf(m, few);
    EXPECT_NE(msg.find("too few manoeuvre samples: 3"), std::string::npos) << m << ": " << msg;
  }
  few = in;
  few.target_window.resize(3);
  for (const auto& m : kWindowMethods) {
    const std::string msg = errorOf(m, few);
    EXPECT_NE(msg.find("too few target-window samples: 3"), std::string::npos) << m << ": " << msg;
  }
  few.target_window.clear();
  EXPECT_NE(errorOf("joint", few).find("no target-window samples"), std::string::npos);
}

TEST_F(Degenerate, AllManoeuvreSamplesAtOneAttitude) {
  const Quat q = attitudeFromEuler(0.3, 0.1, -0.2);
  for (std::size_t s = 0; s < in.manoeuvre.size(); ++s) {
    in.manoeuvre_attitude[s] = q;
    in.manoeuvre[s] = array.readUniform(q.conjugate() * kEarth);
    for (auto& v : in.manoeuvre[s]) v += Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.05;  // noise only
  }
  for (const auto& m : kManoeuvreMethods) {
    const std::string msg = errorOf(m, in);
    EXPECT_NE(msg.find("at one attitude"), std::string::npos) << m << ": " << msg;
  }
}

TEST_F(Degenerate, NaNInTheWindowNamesSampleAndSensor) {
  in.target_window[7][2][1] = std::numeric_limits<double>::quiet_NaN();
  for (const auto& m : {std::string("seed-constraints"), std::string("joint"), std::string("ga")}) {
    const std::string msg = errorOf(m, in);
    EXPECT_NE(msg.find("target window sample 7, sensor 3, component y is NaN"), std::string::npos) << m << ": " << msg;
  }
  in.target_window[7][2][1] = 0.0;
  in.manoeuvre[4][0][2] = std::numeric_limits<double>::infinity();
  EXPECT_NE(errorOf("sensor-level", in).find("manoeuvre sample 4, sensor 1, component z is infinite"), std::string::npos);
}

TEST_F(Degenerate, InconsistentBounds) {
  EfBounds b = efBounds(paperRanges(), array.geometry);
  b.lo[efIndexF(1, 2)] = 1.0;
  b.hi[efIndexF(1, 2)] = -1.0;
  try {
    checkBounds(b);
    FAIL() << "lo > hi accepted";
  } catch (const IdentificationError& e) {
    EXPECT_NE(std::string(e.what()).find("F(2,3) has lo = 1 > hi = -1"), std::string::npos) << e.what();
  }
  in.ranges.scale = -0.01;  // negative range: the bounds would have lo > hi
  EXPECT_NE(errorOf("seed-constraints", in).find("scale"), std::string::npos);
  in.ranges = ErrorRanges{};
  EXPECT_NE(errorOf("uniform-field", in).find("error ranges are all zero"), std::string::npos);
}

TEST_F(Degenerate, UnknownMethodListsTheKnownOnes) {
  try {
    identify("least-squares", in);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'least-squares'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("reference-magnetometer"), std::string::npos);
  }
}

TEST_F(Degenerate, AttitudesMustMatchTheManoeuvre) {
  in.manoeuvre_attitude.pop_back();
  EXPECT_NE(errorOf("sensor-level", in).find("29 manoeuvre attitudes for 30 manoeuvre samples"), std::string::npos);
}

}  // namespace
}  // namespace magtensor::test

namespace magtensor::test {
namespace {

// Heading changes only: B'_1 sweeps a plane (an ellipse), so E cannot be separated from F along
// the normal: uniform-field reports rank 27 and pins the rest; sensor-level cannot fit its
// ellipsoids and says so.
TEST(PartialExcitation, HeadingOnlyManoeuvre) {
  Random rng(88);
  const Array array(rightAngle(1.0), rng, paperRanges());
  IdentificationInput in = manoeuvreInput(array, rng, 60, 0.0);
  const Calibration cal = identify("uniform-field", in);
  EXPECT_EQ(cal.rank, 27);
  EXPECT_EQ(cal.undetermined.size(), 9u);
  EXPECT_NE(cal.pinning.find("minimum norm"), std::string::npos);
  try {
    identify("sensor-level", in);
    FAIL() << "sensor-level accepted a heading-only manoeuvre";
  } catch (const IdentificationError& e) {
    EXPECT_NE(std::string(e.what()).find("vary heading, pitch and roll"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace magtensor::test
