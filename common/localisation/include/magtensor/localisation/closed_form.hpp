#pragma once
// Closed-form dipole localisation (METHOD §9; Nara et al., IEEE Trans. Magn. 42(10), 2006).
//
// A dipole field is homogeneous of degree −3 in r = x − x0, so (Euler) G r = −3 B_t and
//     x0 = x + 3 G⁻¹ B_t,      m = (4π r³/μ0) ((3/2) r̂r̂ᵀ − I) B_t
// (the second is the inverse of B = (μ0/4π r³)(3 r̂r̂ᵀ − I) m: eigenvalues 2 along r̂, −1 across
// it). B_t is the target's field: calibrated field minus the estimated background.
//
// Conditioning (physics, not in METHOD): a dipole's tensor has eigenvalues (3μ0|m|/4πr⁴)·
// {c, (−c ± √(5c²+4))/2} with c = m̂·r̂. The first, for the eigenvector m × r, vanishes when
// m ⊥ r (closest approach of the reference pass), so cond(G) → ∞ there although the geometry
// is benign: r and B_t have no component along m × r. The solve therefore uses the symmetric,
// traceless part of G and, when its smallest |λ| is small, drops that eigen-direction v3 (exact
// for a point dipole; the other two have |λ| ≥ 3μ0|m|/4πr⁴ ≥ |λ_max|/2, so what is inverted is
// always well conditioned). A large cond(G) is therefore reported, not refused. What is refused: a tensor
// at the noise level (far from any target), an inconsistent tensor (asymmetric or trace part,
// impossible in a source-free field, §1), and a target field with a large component along v3
// (a dipole's field lies in the m–r plane, ⊥ v3). Eigenvalues alone cannot reject anything:
// every symmetric traceless tensor is some dipole's tensor.
//
// Finite baseline (METHOD §2): the difference tensor is the gradient averaged along the edges,
// wrong by O(L/R) (≈ 2–3 % of range on the reference pass). After the first Euler solve the
// estimate predicts that error (difference tensor and mean field of the estimated dipole over
// the actual tetrahedron, minus the point values at the centroid); subtracting it and solving
// again removes it to O((L/R)²). `baseline_corrections` sets how many times (0 = plain Nara).
#include <string>

#include "magtensor/core/dipole.hpp"
#include "magtensor/localisation/observation.hpp"
#include "magtensor/localisation/result.hpp"

namespace magtensor {

struct ClosedFormOptions {
  // No target signal: ‖Ĝ‖_F below this (nT/m). ≈ 10× the noise floor of a 1 m tetrahedron with
  // 0.05 nT sensors (≈ 0.2 nT/m); the reference dipole gives it at ≈ 160 m.
  double min_gradient_norm_nT_per_m = 2.0;
  // Not a dipole: |v3·B_t| / |B_t| above this (0 for a point dipole; the difference tensor's
  // O(L/R) error and the noise make it a few %).
  double max_field_off_plane = 0.25;
  // Inconsistent tensor: ‖Ĝ − sym-traceless(Ĝ)‖_F / ‖Ĝ‖_F above this (0 for a source-free
  // field, §1; an uncompensated instrument shows its errors here).
  double max_inconsistency = 0.5;
  // Range gate (m): estimates farther than this from the array are refused.
  double max_range_m = 150.0;
  // Near field: a target closer than this many longest-edge lengths is refused (the point
  // tensor and the difference tensor no longer describe the same thing).
  double min_range_baselines = 3.0;
  int baseline_corrections = 1;
  // v3 is dropped only when |λ3| < drop_eigenvalue_ratio·|λ2| (|c| ≲ 0.45 at 0.5): near m ∥ r
  // λ2 and λ3 are nearly degenerate, v3 is then ill-determined while λ3 is not small, and the
  // full inverse (cond ≤ 4 there) is the better-conditioned choice.
  double drop_eigenvalue_ratio = 0.5;
};

// Euler solution at one point: offset r = x − x0 and moment, from a tensor and the target field.
struct EulerSolution {
  Vec3 offset = Vec3::Zero();  // r = x − x0 (m), frame of the inputs
  Vec3 moment = Vec3::Zero();  // A·m², frame of the inputs
  double condition = 0.0;         // |λ_max| / |λ_min| of the symmetric traceless part
  double field_off_plane = 0.0;   // |v3·B_t| / |B_t|
  double inconsistency = 0.0;     // ‖G − sym-traceless(G)‖_F / ‖G‖_F
};

// Pure: refuses (reason names the quantity and the threshold) a tensor below the noise, an
// inconsistent tensor or a field that is not a dipole's. Range gating is left to the caller.
Result<EulerSolution> solveEuler(const Mat3& tensor, const Vec3& target_field,
                                 const ClosedFormOptions& options = {});

// m from r and B_t (§9), the inverse of the dipole formula.
Vec3 momentFromField(const Vec3& offset, const Vec3& target_field);

struct ClosedFormEstimate {
  Dipole dipole;                   // world frame (NED)
  double range_m = 0.0;            // |centroid − x0|
  double condition = 0.0;          // of the last solve (see EulerSolution)
  double field_off_plane = 0.0;
  double inconsistency = 0.0;
  int corrections = 0;             // finite-baseline corrections applied
  Dipole uncorrected;              // the plain Nara estimate (first solve)
};

// What a tetrahedron at `pose` would output for one dipole, world frame: the difference tensor
// (§2, nominal positions) and the mean of the four sensor fields.
struct ArrayResponse {
  Mat3 tensor_world = Mat3::Zero();
  Vec3 mean_field_world = Vec3::Zero();
};
ArrayResponse predictedArrayResponse(const Dipole& dipole, const Pose& pose,
                                     const Tetrahedron& geometry);

// The closed form on one observation, at the array centroid, with the background removed
// from the mean of the four calibrated fields. All outputs in the world frame.
Result<ClosedFormEstimate> closedFormEstimate(const ArrayObservation& obs,
                                              const Tetrahedron& geometry,
                                              const Vec3& background_world,
                                              const ClosedFormOptions& options = {});

}  // namespace magtensor
