#pragma once
// Linearised tensor error model (METHOD §4): G' = G + E·B1m + F.
//
// Parameter layout, used everywhere a 36-vector θ appears (identification, DDS topics,
// rank reports):
//   θ[9·j + 3·k + c] = E(j, 3k + c) = (e_k)(j, c)   j: field row, k: tensor column, c: B'_1 component
//   θ[27 + 3·j + k]  = F(j, k)
// so D_jk = Σ_c θ[9j+3k+c]·B'_1[c] + θ[27+3j+k]: each of the 9 error entries is affine in B'_1
// with its own 4 constants (E in 1/m, F in nT/m).
#include <string>

#include "magtensor/core/types.hpp"

namespace magtensor {

constexpr int kEfParameterCount = 36;
using EfVector = Eigen::Matrix<double, kEfParameterCount, 1>;
using EfRow = Eigen::Matrix<double, 1, kEfParameterCount>;

struct EfParameters {
  Mat39 E = Mat39::Zero();
  Mat3 F = Mat3::Zero();

  EfVector toVector() const;
  static EfParameters fromVector(const EfVector& theta);
};

// Index into θ of E(j, 3k + c) and of F(j, k).
constexpr int efIndexE(int j, int k, int c) { return 9 * j + 3 * k + c; }
constexpr int efIndexF(int j, int k) { return 27 + 3 * j + k; }
// Human-readable name of θ[index], e.g. "E(2,5)" or "F(1,3)" (1-based like the paper).
std::string efParameterName(int index);

// D = E·B1m + F with B1m = blockdiag(B'_1, B'_1, B'_1).
Mat3 modelError(const EfParameters& p, const Vec3& b1_measured);
// ∂D_jk/∂θ: the row that maps θ to the error entry (j, k) for a given B'_1.
EfRow errorEntryRow(int j, int k, const Vec3& b1_measured);
// Eq. (27): Ĝ = G' − Ê·B1m − F̂.
Mat3 compensateEf(const Mat3& g_measured, const Vec3& b1_measured, const EfParameters& p);

// §4: E and F from the four sensors' K_i, C_i and the inverse edge matrix a used to difference:
//   k_i1 = (K_i − K_1)(I + K_1)⁻¹,  e_k = Σ_j a_jk k_(j+1)1,
//   F = (C21 − k21 C1, C31 − k31 C1, C41 − k41 C1) a.
EfParameters efFromSensorErrors(const std::array<Mat3, kSensorCount>& K,
                                const SensorVectors& C, const Mat3& edges_inverse);

}  // namespace magtensor
