#pragma once
// Tetrahedron geometry and the difference algorithm (METHOD §2).
#include <stdexcept>
#include <string>

#include "magtensor/core/types.hpp"

namespace magtensor {

// Raised for a geometry that cannot support the difference algorithm; the message names
// the sensors involved and why.
class GeometryError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class Tetrahedron {
 public:
  // Positions of sensors 1..4 in the body frame (m). Refuses repeated points, three
  // collinear sensors and four coplanar sensors (relative volume below 1e-6).
  explicit Tetrahedron(const SensorVectors& positions);

  const SensorVectors& positions() const { return positions_; }
  // A = [r2−r1, r3−r1, r4−r1] (columns) and its inverse.
  const Mat3& edges() const { return edges_; }
  const Mat3& edgesInverse() const { return edges_inv_; }
  Vec3 centroid() const;

  // §2: G = (B21 B31 B41) A⁻¹ with B_i1 = B_i − B_1.
  Mat3 gradient(const SensorVectors& fields) const;
  // (B21 B31 B41) as a 3×3 matrix (columns).
  static Mat3 differences(const SensorVectors& fields);

 private:
  SensorVectors positions_;
  Mat3 edges_;
  Mat3 edges_inv_;
};

}  // namespace magtensor
