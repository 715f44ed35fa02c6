// Ipopt solver for the scalar (ellipsoid) calibration of one sensor (sensor_level.hpp):
//   z = (t11, t12, t13, t22, t23, t33, p1, p2, p3),  v_s = T u_s − p,  r_s = (|v_s|² − 1)/2
//   f = (1/N) Σ r_s²,  ∇f = (2/N) Σ r_s Jvᵀv_s,  ∇²f = (2/N) Σ (Jvᵀv_s v_sᵀJv + r_s JvᵀJv)
// with Jv = ∂v/∂z (3×9, depends on u_s only). Exact gradient and Hessian.
#include <cmath>

#include <coin/IpTNLP.hpp>

#include "ipopt_common.hpp"
#include "magtensor/identification/identify.hpp"
#include "magtensor/identification/linear_problem.hpp"
#include "magtensor/identification/sensor_level.hpp"

namespace magtensor {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat39v = Eigen::Matrix<double, 3, 9>;

Mat39v jacobianV(const Vec3& u) {
  Mat39v J = Mat39v::Zero();
  J(0, 0) = u[0]; J(0, 1) = u[1]; J(0, 2) = u[2]; J(0, 6) = -1.0;
  J(1, 3) = u[1]; J(1, 4) = u[2]; J(1, 7) = -1.0;
  J(2, 5) = u[2]; J(2, 8) = -1.0;
  return J;
}

Vec3 residualVector(const Vec9& z, const Vec3& u) { return jacobianV(u) * z; }  // v = T u − p is linear in z

class ScalarFitNlp : public Ipopt::TNLP {
 public:
  ScalarFitNlp(std::vector<Vec3> u, Vec9 start) : u_(std::move(u)), start_(start), z_(start) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = 9;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = 45;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -1e19;
      x_u[i] = 1e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = start_[i];
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    const Vec9 z = Eigen::Map<const Vec9>(x);
    double sum = 0.0;
    for (const Vec3& u : u_) {
      const double r = 0.5 * (residualVector(z, u).squaredNorm() - 1.0);
      sum += r * r;
    }
    f = sum / static_cast<double>(u_.size());
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    const Vec9 z = Eigen::Map<const Vec9>(x);
    Vec9 g = Vec9::Zero();
    for (const Vec3& u : u_) {
      const Mat39v J = jacobianV(u);
      const Vec3 v = J * z;
      g += (v.squaredNorm() - 1.0) * (J.transpose() * v);  // 2 r ∇r
    }
    Eigen::Map<Vec9> out(grad);
    out = g / static_cast<double>(u_.size());
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    if (!values) {
      Index e = 0;
      for (Index i = 0; i < 9; ++i)
        for (Index j = 0; j <= i; ++j, ++e) {
          iRow[e] = i;
          jCol[e] = j;
        }
      return true;
    }
    const Vec9 z = Eigen::Map<const Vec9>(x);
    Eigen::Matrix<double, 9, 9> H = Eigen::Matrix<double, 9, 9>::Zero();
    for (const Vec3& u : u_) {
      const Mat39v J = jacobianV(u);
      const Vec3 v = J * z;
      const Vec9 grad_r = J.transpose() * v;
      const double r = 0.5 * (v.squaredNorm() - 1.0);
      H += 2.0 * (grad_r * grad_r.transpose() + r * (J.transpose() * J));
    }
    H *= obj_factor / static_cast<double>(u_.size());
    Index e = 0;
    for (Index i = 0; i < 9; ++i)
      for (Index j = 0; j <= i; ++j, ++e) values[e] = H(i, j);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*, const Number*,
                         Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    z_ = Eigen::Map<const Vec9>(x);
  }
  const Vec9& solution() const { return z_; }

 private:
  std::vector<Vec3> u_;
  Vec9 start_, z_;
};

}  // namespace

ScalarFit scalarCalibration(const std::vector<Vec3>& readings, double h, const Mat3& T0, const Vec3& o0) {
  if (readings.size() < 9)
    throw IdentificationError("scalar calibration: " + std::to_string(readings.size()) +
                              " readings, needs at least 9 for 9 parameters");
  if (!(h > 0.0) || !std::isfinite(h))
    throw IdentificationError("scalar calibration: field magnitude must be positive and finite");
  std::vector<Vec3> u;
  u.reserve(readings.size());
  for (const Vec3& b : readings) u.push_back(b / h);
  Vec9 z0;
  const Vec3 p0 = T0 * o0 / h;
  z0 << T0(0, 0), T0(0, 1), T0(0, 2), T0(1, 1), T0(1, 2), T0(2, 2), p0;

  Ipopt::SmartPtr<ScalarFitNlp> nlp = new ScalarFitNlp(u, z0);
  auto app = detail::makeIpopt(1e-15, false);
  app->Options()->SetNumericValue("acceptable_tol", 1e-11);
  if (app->Initialize("") != Ipopt::Solve_Succeeded)  // "": never read a stray ipopt.opt
    throw IdentificationError("Ipopt failed to initialise");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  ScalarFit fit;
  fit.status = detail::ipoptStatusName(status);
  fit.iterations = Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  if (!detail::ipoptSucceeded(status))
    throw IdentificationError("Ipopt did not solve the scalar calibration: " + fit.status);
  const Vec9& z = nlp->solution();
  fit.T << z[0], z[1], z[2], 0.0, z[3], z[4], 0.0, 0.0, z[5];
  fit.offset = h * fit.T.triangularView<Eigen::Upper>().solve(z.tail<3>());

  Eigen::MatrixXd jac(static_cast<Eigen::Index>(u.size()), 9);
  double sum = 0.0;
  for (std::size_t s = 0; s < u.size(); ++s) {
    const Mat39v J = jacobianV(u[s]);
    const Vec3 v = J * z;
    jac.row(static_cast<Eigen::Index>(s)) = (J.transpose() * v).transpose();
    const double e = h * (v.norm() - 1.0);
    sum += e * e;
  }
  fit.residual_rms = std::sqrt(sum / static_cast<double>(u.size()));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac);
  const Eigen::VectorXd sv = svd.singularValues();
  fit.rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv[i] > kRankRelativeTolerance * sv[0]) ++fit.rank;
  return fit;
}

}  // namespace magtensor
