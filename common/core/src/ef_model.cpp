#include "magtensor/core/ef_model.hpp"

namespace magtensor {

EfVector EfParameters::toVector() const {
  EfVector t;
  for (int j = 0; j < 3; ++j)
    for (int m = 0; m < 9; ++m) t[9 * j + m] = E(j, m);
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) t[efIndexF(j, k)] = F(j, k);
  return t;
}

EfParameters EfParameters::fromVector(const EfVector& t) {
  EfParameters p;
  for (int j = 0; j < 3; ++j)
    for (int m = 0; m < 9; ++m) p.E(j, m) = t[9 * j + m];
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) p.F(j, k) = t[efIndexF(j, k)];
  return p;
}

std::string efParameterName(int index) {
  if (index < 27) return "E(" + std::to_string(index / 9 + 1) + "," + std::to_string(index % 9 + 1) + ")";
  const int f = index - 27;
  return "F(" + std::to_string(f / 3 + 1) + "," + std::to_string(f % 3 + 1) + ")";
}

Mat3 modelError(const EfParameters& p, const Vec3& b1) {
  Mat3 D;  // §4: D[:,k] = e_k B'_1 + F[:,k]
  for (int k = 0; k < 3; ++k) D.col(k) = p.E.middleCols<3>(3 * k) * b1 + p.F.col(k);
  return D;
}

EfRow errorEntryRow(int j, int k, const Vec3& b1) {
  EfRow row = EfRow::Zero();
  for (int c = 0; c < 3; ++c) row[efIndexE(j, k, c)] = b1[c];
  row[efIndexF(j, k)] = 1.0;
  return row;
}

Mat3 compensateEf(const Mat3& g_measured, const Vec3& b1, const EfParameters& p) {
  return g_measured - modelError(p, b1);  // eq. (27)
}

EfParameters efFromSensorErrors(const std::array<Mat3, kSensorCount>& K, const SensorVectors& C,
                                const Mat3& a) {
  // §4 eq. (19)-(25). B_1 = (I + K_1)⁻¹ (B'_1 − C_1), so K_i1 B_1 = k_i1 B'_1 − k_i1 C_1.
  const Mat3 inv1 = (Mat3::Identity() + K[0]).inverse();
  std::array<Mat3, 3> k;  // k_(j+1)1, j = 0..2
  Mat3 offsets;           // columns C_(j+1)1 − k_(j+1)1 C_1
  for (int j = 0; j < 3; ++j) {
    k[j] = (K[j + 1] - K[0]) * inv1;
    offsets.col(j) = (C[j + 1] - C[0]) - k[j] * C[0];
  }
  EfParameters p;
  for (int col = 0; col < 3; ++col) {
    Mat3 e = Mat3::Zero();
    for (int j = 0; j < 3; ++j) e += a(j, col) * k[j];
    p.E.middleCols<3>(3 * col) = e;
  }
  p.F = offsets * a;
  return p;
}

}  // namespace magtensor
