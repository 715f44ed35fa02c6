#pragma once
// Error model of one triaxial magnetometer (METHOD §3): B' = (I + K) B + C.
#include "magtensor/core/types.hpp"

namespace magtensor {

// The named error parameters of one sensor, as in METHOD §3 / §8 Table 1.
struct SensorErrors {
  Vec3 nonorthogonality = Vec3::Zero();  // ψ, θ, φ (rad)
  Vec3 scale = Vec3::Zero();             // s_x, s_y, s_z (dimensionless)
  Vec3 offset = Vec3::Zero();            // C_x, C_y, C_z (nT), before the misalignment matrix
  Vec3 misalignment = Vec3::Zero();      // α, β, γ (rad)
};

// K of §3: diag(s), K12 = φ+α, K13 = θ−γ, K21 = −α, K23 = β+ψ, K31 = γ, K32 = −β.
Mat3 errorMatrixK(const SensorErrors& e);
// The misalignment matrix of §3 that multiplies the offsets (the paper's "−g" is −γ).
Mat3 misalignmentMatrix(const Vec3& misalignment);
// C of §3 = misalignmentMatrix(α, β, γ) · (C_x, C_y, C_z).
Vec3 errorOffsetC(const SensorErrors& e);

// Affine reading model B' = M B + c (M = I + K, c = C).
struct SensorResponse {
  Mat3 M = Mat3::Identity();
  Vec3 c = Vec3::Zero();
  Vec3 measure(const Vec3& field) const { return M * field + c; }
  static SensorResponse fromErrors(const SensorErrors& e);
};

// A correction applied to a raw reading: B̂ = M (B' − offset). The identity by default.
struct SensorCorrection {
  Mat3 M = Mat3::Identity();
  Vec3 offset = Vec3::Zero();
  Vec3 apply(const Vec3& raw) const { return M * (raw - offset); }
  // The exact inverse of a response (what a perfect sensor-level calibration finds).
  static SensorCorrection inverseOf(const SensorResponse& r);
};

}  // namespace magtensor
