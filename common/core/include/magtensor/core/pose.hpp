#pragma once
// Vehicle pose. World frame: x north, y east, z down (NED). Body frame: x forward,
// y starboard, z down. The attitude quaternion rotates body vectors into the world frame.
#include "magtensor/core/types.hpp"

namespace magtensor {

struct Pose {
  Vec3 position = Vec3::Zero();  // body origin in the world frame (m)
  Quat attitude = Quat::Identity();

  Vec3 toWorld(const Vec3& body_point) const { return position + attitude * body_point; }
  Vec3 vectorToBody(const Vec3& world_vector) const { return attitude.conjugate() * world_vector; }
  Mat3 tensorToBody(const Mat3& world_tensor) const;  // Rᵀ G R
};

// Z-Y-X (heading, pitch, roll) Euler angles in rad to the body→world quaternion.
Quat attitudeFromEuler(double heading, double pitch, double roll);

}  // namespace magtensor
