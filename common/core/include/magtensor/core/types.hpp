#pragma once
// Small value types shared by the whole suite. Units (METHOD, header): field nT,
// gradient nT/m, length m, moment A·m², angles rad in code.
#include <Eigen/Dense>
#include <array>

namespace magtensor {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat39 = Eigen::Matrix<double, 3, 9>;
using Quat = Eigen::Quaterniond;

constexpr int kSensorCount = 4;
using SensorVectors = std::array<Vec3, kSensorCount>;  // one vector per magnetometer, index 0 = sensor 1

}  // namespace magtensor
