#include "magtensor/localisation/closed_form.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace magtensor {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

double longestEdge(const Tetrahedron& g) {
  double L = 0.0;
  const auto& p = g.positions();
  for (int i = 0; i < kSensorCount; ++i)
    for (int j = i + 1; j < kSensorCount; ++j) L = std::max(L, (p[i] - p[j]).norm());
  return L;
}

}  // namespace

Vec3 momentFromField(const Vec3& offset, const Vec3& target_field) {
  const double r = offset.norm();
  const Vec3 u = offset / r;
  // §9: m = (4π r³/μ0)((3/2) r̂r̂ᵀ − I) B_t
  return (r * r * r / kMu0Over4Pi_nT_m_per_A) *
         (1.5 * u * u.transpose() - Mat3::Identity()) * target_field;
}

Result<EulerSolution> solveEuler(const Mat3& tensor, const Vec3& target_field,
                                 const ClosedFormOptions& options) {
  using R = Result<EulerSolution>;
  if (!tensor.allFinite() || !target_field.allFinite())
    return R::refused("tensor or field not finite");
  const double norm = tensor.norm();
  if (norm < options.min_gradient_norm_nT_per_m)
    return R::refused("tensor below noise: |G| = " + fmt(norm) + " nT/m < " +
                      fmt(options.min_gradient_norm_nT_per_m));

  // Symmetric traceless part (§1): the best source-free tensor near the measured one.
  const Mat3 sym = 0.5 * (tensor + tensor.transpose());
  const Mat3 s = sym - (sym.trace() / 3.0) * Mat3::Identity();
  EulerSolution sol;
  sol.inconsistency = (tensor - s).norm() / norm;
  if (sol.inconsistency > options.max_inconsistency)
    return R::refused("inconsistent tensor: asymmetric/trace part " + fmt(sol.inconsistency) +
                      " of |G| > " + fmt(options.max_inconsistency));

  const Eigen::SelfAdjointEigenSolver<Mat3> eig(s);
  const Vec3& lambda = eig.eigenvalues();
  std::array<int, 3> idx{0, 1, 2};  // by decreasing |λ|
  std::sort(idx.begin(), idx.end(),
            [&](int a, int b) { return std::abs(lambda[a]) > std::abs(lambda[b]); });
  const double l_max = std::abs(lambda[idx[0]]);
  const double l_min = std::abs(lambda[idx[2]]);
  sol.condition = l_min > 0.0 ? l_max / l_min : std::numeric_limits<double>::infinity();
  const double bt = target_field.norm();
  if (bt == 0.0) return R::refused("no target field (B_t = 0)");
  sol.field_off_plane = std::abs(eig.eigenvectors().col(idx[2]).dot(target_field)) / bt;
  if (sol.field_off_plane > options.max_field_off_plane)
    return R::refused("field not a dipole's: |v3.Bt|/|Bt| = " + fmt(sol.field_off_plane) +
                      " > " + fmt(options.max_field_off_plane) + " (cond " +
                      fmt(sol.condition) + ")");

  // Euler G r = −3 B_t in the eigenbasis; when small, the third direction (m × r for a point
  // dipole, along which r has no component) is dropped instead of inverted.
  Vec3 r = Vec3::Zero();
  const int kept =
      std::abs(lambda[idx[2]]) < options.drop_eigenvalue_ratio * std::abs(lambda[idx[1]]) ? 2 : 3;
  for (int k = 0; k < kept; ++k) {
    const Vec3 v = eig.eigenvectors().col(idx[k]);
    r += (-3.0 * v.dot(target_field) / lambda[idx[k]]) * v;
  }
  if (!r.allFinite() || r.norm() == 0.0) return R::refused("Euler solution degenerate (r = 0)");
  sol.offset = r;
  sol.moment = momentFromField(r, target_field);
  return R::ok(sol);
}

ArrayResponse predictedArrayResponse(const Dipole& dipole, const Pose& pose,
                                     const Tetrahedron& geometry) {
  SensorVectors body;
  ArrayResponse out;
  for (int i = 0; i < kSensorCount; ++i) {
    const Vec3 b = dipoleField(dipole, pose.toWorld(geometry.positions()[i]));
    out.mean_field_world += b / kSensorCount;
    body[i] = pose.vectorToBody(b);
  }
  const Mat3 R = pose.attitude.toRotationMatrix();
  out.tensor_world = R * geometry.gradient(body) * R.transpose();
  return out;
}

Result<ClosedFormEstimate> closedFormEstimate(const ArrayObservation& obs,
                                              const Tetrahedron& geometry,
                                              const Vec3& background_world,
                                              const ClosedFormOptions& options) {
  using R = Result<ClosedFormEstimate>;
  const Mat3 g = tensorWorld(obs);
  const Vec3 bt = meanFieldWorld(obs) - background_world;
  const Vec3 x = centroidWorld(obs, geometry);
  const double min_range = options.min_range_baselines * longestEdge(geometry);

  ClosedFormEstimate est;
  auto sol = solveEuler(g, bt, options);
  for (int pass = 0;; ++pass) {
    if (!sol) return R::refused(pass == 0 ? sol.reason() : "after correction: " + sol.reason());
    est.dipole = Dipole{x - sol->offset, sol->moment};
    est.range_m = sol->offset.norm();
    est.condition = sol->condition;
    est.field_off_plane = sol->field_off_plane;
    est.inconsistency = sol->inconsistency;
    est.corrections = pass;
    if (pass == 0) est.uncorrected = est.dipole;
    if (est.range_m > options.max_range_m)
      return R::refused("out of range: " + fmt(est.range_m) + " m > " + fmt(options.max_range_m));
    if (est.range_m < min_range)
      return R::refused("target in the array's near field: " + fmt(est.range_m) + " m < " +
                        fmt(min_range));
    if (pass == options.baseline_corrections) break;
    // §2 finite baseline: what the tetrahedron reports for this dipole minus the point values.
    const ArrayResponse resp = predictedArrayResponse(est.dipole, obs.pose, geometry);
    const Mat3 dg = resp.tensor_world - dipoleGradient(est.dipole, x);
    const Vec3 db = resp.mean_field_world - dipoleField(est.dipole, x);
    sol = solveEuler(g - dg, bt - db, options);
  }
  return R::ok(est);
}

}  // namespace magtensor
