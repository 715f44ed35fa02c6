#include "magtensor/core/pose.hpp"

namespace magtensor {

Mat3 Pose::tensorToBody(const Mat3& g_world) const {
  const Mat3 R = attitude.toRotationMatrix();  // body→world
  return R.transpose() * g_world * R;
}

Quat attitudeFromEuler(double heading, double pitch, double roll) {
  using Eigen::AngleAxisd;
  return Quat(AngleAxisd(heading, Vec3::UnitZ()) * AngleAxisd(pitch, Vec3::UnitY()) *
              AngleAxisd(roll, Vec3::UnitX()));
}

}  // namespace magtensor
