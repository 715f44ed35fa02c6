// Ipopt reads ./ipopt.opt when initialised without a file name; the identification must not,
// or a file left in a process's working directory would silently change its results.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "magtensor/identification/identify.hpp"
#include "test_support.hpp"

namespace magtensor::test {
namespace {

class InDirectoryWithIpoptOpt : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/magtensor-ipopt-opt-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::ofstream(dir_ + "/ipopt.opt") << "max_iter 0\n";  // would stop every solve at once
    ASSERT_NE(getcwd(previous_, sizeof previous_), nullptr);
    ASSERT_EQ(chdir(dir_.c_str()), 0);
  }
  void TearDown() override {
    EXPECT_EQ(chdir(previous_), 0);
    std::remove((dir_ + "/ipopt.opt").c_str());
    rmdir(dir_.c_str());
  }
  std::string dir_;
  char previous_[4096] = {};
};

TEST_F(InDirectoryWithIpoptOpt, IpoptMethodsIgnoreTheFile) {
  Random rng(31);
  const Array array(rightAngle(1.0), rng, paperRanges());
  const IdentificationInput in = manoeuvreInput(array, rng, 60);
  const Calibration ef = identify("uniform-field", in);
  EXPECT_LT(relativeError(ef.ef.E, array.trueEf().E), 1e-6);
  EXPECT_GT(ef.iterations, 0);
  const Calibration sensors = identify("sensor-level", in);
  for (int i = 0; i < kSensorCount; ++i)
    EXPECT_LT(relativeError(sensors.sensors[i].M, SensorCorrection::inverseOf(array.response[i]).M),
              1e-6);
}

}  // namespace
}  // namespace magtensor::test
