#pragma once
// Box bounds on the 36 E/F parameters, derived from the configured error ranges (METHOD §3, §4).
//
// Derivation (one place: efBounds()). With r_no, r_s, r_c, r_mis the ranges of the
// non-orthogonality angles, scale factors, offsets and misalignment angles:
//   |K(c,c)| ≤ r_s,  |K(r,c)| ≤ r_no + r_mis (r ≠ c)                      (§3, conservative:
//                                              K21, K31, K32 only hold one angle)
//   K_i1 = K_i − K_1:  |K_i1(r,c)| ≤ 2 Kmax(r,c)
//   k_i1 = K_i1 (I+K_1)⁻¹ = K_i1 − K_i1 K_1 (I+K_1)⁻¹; with κ = max row sum of Kmax
//     (a bound on ‖K_1‖∞), |k_i1(r,c)| ≤ kmax(r,c) = 2 Kmax(r,c) + 2 rowsum_r(Kmax) κ/(1−κ)
//   e_k = Σ_m a_mk k_(m+1)1:  |E(j, 3k+c)| ≤ Σ_m |a_mk| kmax(j,c)
//   |C(r)| ≤ cmax = r_c (1 + 2 r_mis)  (row of the misalignment matrix times the offsets)
//   F(:,k) = Σ_m (C_(m+1)1 − k_(m+1)1 C_1) a_mk:
//     |F(j,k)| ≤ Σ_m |a_mk| (2 cmax + cmax Σ_c kmax(j,c))
// with a = A⁻¹ of the nominal geometry (the E/F the compensation uses, §2). The installation
// range does not enter: installation errors belong to the instrument output G_ideal (§2).
// The bounds are symmetric, lo = −hi.
#include <Eigen/Dense>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/scenario/scenario.hpp"

namespace magtensor {

struct EfBounds {
  EfVector lo = EfVector::Zero();
  EfVector hi = EfVector::Zero();
};

// Throws IdentificationError for a negative or non-finite range, or ranges that leave every
// error at zero (nothing to identify), naming the field of ErrorRanges.
EfBounds efBounds(const ErrorRanges& ranges, const Tetrahedron& geometry);

// Throws IdentificationError naming the first parameter with lo > hi (or lo = hi, an empty
// interval the interior-point solver cannot work in) or a non-finite bound.
void checkBounds(const EfBounds& bounds);

}  // namespace magtensor
