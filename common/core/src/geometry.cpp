#include "magtensor/core/geometry.hpp"

#include <cmath>
#include <sstream>

namespace magtensor {
namespace {

// Relative tolerances: distances and volumes are compared with the tetrahedron's own size so
// that the checks do not depend on units or scale.
constexpr double kRepeatTolerance = 1e-9;
constexpr double kCollinearTolerance = 1e-6;
constexpr double kCoplanarTolerance = 1e-6;

std::string sensorList(std::initializer_list<int> ids) {
  std::ostringstream s;
  bool first = true;
  for (int id : ids) {
    s << (first ? "" : ", ") << id;
    first = false;
  }
  return s.str();
}

}  // namespace

Tetrahedron::Tetrahedron(const SensorVectors& positions) : positions_(positions) {
  for (int i = 0; i < kSensorCount; ++i)
    if (!positions_[i].allFinite())
      throw GeometryError("tetrahedron: sensor " + std::to_string(i + 1) +
                          " position is not finite");
  double size = 0.0;
  for (int i = 0; i < kSensorCount; ++i)
    for (int j = i + 1; j < kSensorCount; ++j)
      size = std::max(size, (positions_[i] - positions_[j]).norm());
  if (size == 0.0) throw GeometryError("tetrahedron: all four sensors are at the same point");

  for (int i = 0; i < kSensorCount; ++i)
    for (int j = i + 1; j < kSensorCount; ++j)
      if ((positions_[i] - positions_[j]).norm() <= kRepeatTolerance * size)
        throw GeometryError("tetrahedron: sensors " + sensorList({i + 1, j + 1}) +
                            " are at the same position; four distinct points are needed");

  // Three collinear sensors make every tetrahedron through them flat; name the triple.
  for (int i = 0; i < kSensorCount; ++i)
    for (int j = i + 1; j < kSensorCount; ++j)
      for (int k = j + 1; k < kSensorCount; ++k) {
        const double area =
            (positions_[j] - positions_[i]).cross(positions_[k] - positions_[i]).norm();
        if (area <= kCollinearTolerance * size * size)
          throw GeometryError("tetrahedron: sensors " + sensorList({i + 1, j + 1, k + 1}) +
                              " are collinear; the difference algorithm needs a solid tetrahedron");
      }

  for (int c = 0; c < 3; ++c) edges_.col(c) = positions_[c + 1] - positions_[0];
  const double volume6 = std::abs(edges_.determinant());
  if (volume6 <= kCoplanarTolerance * size * size * size)
    throw GeometryError(
        "tetrahedron: sensors 1, 2, 3, 4 are coplanar (volume " + std::to_string(volume6 / 6.0) +
        " m^3); the edge matrix A = [r2-r1, r3-r1, r4-r1] is singular");
  edges_inv_ = edges_.inverse();
}

Vec3 Tetrahedron::centroid() const {
  Vec3 c = Vec3::Zero();
  for (const auto& p : positions_) c += p;
  return c / kSensorCount;
}

Mat3 Tetrahedron::differences(const SensorVectors& fields) {
  Mat3 d;
  for (int c = 0; c < 3; ++c) d.col(c) = fields[c + 1] - fields[0];
  return d;
}

Mat3 Tetrahedron::gradient(const SensorVectors& fields) const {
  return differences(fields) * edges_inv_;  // §2 eq. (7)
}

}  // namespace magtensor
