// Ipopt solver for the bounded linear least-squares problems of every E/F method (see
// bounded_least_squares.hpp). Variables z (O(1) by construction), a quadratic objective
//   f(z) = ‖z‖² − 2 z0ᵀz  (Hessian 2I)
// and linear constraints g(z) = C z ∈ [g_lo, g_hi] (the box on θ, each row scaled by its bound).
#include <cmath>

#include <coin/IpTNLP.hpp>

#include "ipopt_common.hpp"
#include "magtensor/identification/bounded_least_squares.hpp"
#include "magtensor/identification/identify.hpp"

namespace magtensor {
namespace detail {

Ipopt::SmartPtr<Ipopt::IpoptApplication> makeIpopt(double tol, bool quadratic) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto opt = app->Options();
  opt->SetIntegerValue("print_level", 0);
  opt->SetStringValue("sb", "yes");
  opt->SetStringValue("hessian_approximation", "exact");
  opt->SetNumericValue("tol", tol);
  opt->SetNumericValue("acceptable_tol", std::max(1e-9, 100 * tol));
  opt->SetIntegerValue("max_iter", 500);
  // MUMPS' default workspace estimate (+1000 %) costs more in allocation than these small
  // systems take to factor; it grows the workspace itself if it runs short.
  opt->SetIntegerValue("mumps_mem_percent", 5);
  if (quadratic) {
    opt->SetStringValue("jac_c_constant", "yes");
    opt->SetStringValue("jac_d_constant", "yes");
    opt->SetStringValue("hessian_constant", "yes");
    opt->SetStringValue("mu_strategy", "adaptive");
  }
  return app;
}

std::string ipoptStatusName(Ipopt::ApplicationReturnStatus s) {
  using namespace Ipopt;
  switch (s) {
    case Solve_Succeeded: return "Solve_Succeeded";
    case Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Diverging_Iterates: return "Diverging_Iterates";
    case User_Requested_Stop: return "User_Requested_Stop";
    case Feasible_Point_Found: return "Feasible_Point_Found";
    case Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Restoration_Failed: return "Restoration_Failed";
    case Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Invalid_Option: return "Invalid_Option";
    case Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Unrecoverable_Exception: return "Unrecoverable_Exception";
    case NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Insufficient_Memory: return "Insufficient_Memory";
    case Internal_Error: return "Internal_Error";
  }
  return "Ipopt status " + std::to_string(static_cast<int>(s));
}

bool ipoptSucceeded(Ipopt::ApplicationReturnStatus s) {
  return s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level;
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

class ReducedLeastSquares : public Ipopt::TNLP {
 public:
  ReducedLeastSquares(Eigen::MatrixXd C, Eigen::VectorXd b_hat, Eigen::VectorXd g_lo,
                      Eigen::VectorXd g_hi, Eigen::VectorXd start)
      : C_(std::move(C)), b_(std::move(b_hat)), g_lo_(std::move(g_lo)), g_hi_(std::move(g_hi)),
        start_(std::move(start)), x_(start_) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Index>(C_.cols());
    m = static_cast<Index>(C_.rows());
    nnz_jac_g = n * m;
    nnz_h_lag = n;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -1e19;
      x_u[i] = 1e19;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = g_lo_[i];
      g_u[i] = g_hi_[i];
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = start_[i];
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> w(x, n);
    f = w.squaredNorm() - 2.0 * b_.dot(w);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> w(x, n);
    Eigen::Map<Eigen::VectorXd>(grad, n) = 2.0 * (w - b_);
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> w(x, n);
    Eigen::Map<Eigen::VectorXd>(g, m) = C_ * w;
    return true;
  }
  bool eval_jac_g(Index n, const Number*, bool, Index m, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    Index e = 0;
    for (Index i = 0; i < m; ++i)
      for (Index j = 0; j < n; ++j, ++e) {
        if (values) values[e] = C_(i, j);
        else {
          iRow[e] = i;
          jCol[e] = j;
        }
      }
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    for (Index i = 0; i < n; ++i) {
      if (values) values[i] = 2.0 * obj_factor;
      else iRow[i] = jCol[i] = i;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    lambda_ = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }
  const Eigen::VectorXd& solution() const { return x_; }
  const Eigen::VectorXd& multipliers() const { return lambda_; }  // > 0 upper, < 0 lower bound

 private:
  Eigen::MatrixXd C_;
  Eigen::VectorXd b_, g_lo_, g_hi_, start_, x_, lambda_;
};

}  // namespace
}  // namespace detail

BoundedSolution solveBoundedLeastSquares(const RankAnalysis& a, const EfBounds& bounds) {
  checkBounds(bounds);
  if (a.rank == 0)
    throw IdentificationError("identification problem determines no combination (rank 0)");
  const Eigen::Index n = a.rank;
  // z = w/‖b‖, so f(z) = ‖z − z0‖² − 1 with z0 = b/‖b‖ a unit vector (Hessian 2I).
  const double bnorm = a.b.norm() > 0.0 ? a.b.norm() : 1.0;
  const Eigen::VectorXd z0 = a.b / bnorm;
  const Eigen::MatrixXd theta_of_z = bnorm * a.determined;  // θ = theta_of_z · z
  const Eigen::VectorXd s = bounds.lo.cwiseAbs().cwiseMax(bounds.hi.cwiseAbs());
  const Eigen::MatrixXd C = s.cwiseInverse().asDiagonal() * theta_of_z;
  const Eigen::VectorXd g_lo = bounds.lo.cwiseQuotient(s), g_hi = bounds.hi.cwiseQuotient(s);
  const Eigen::VectorXd width = g_hi - g_lo;
  auto feasible = [&](const Eigen::VectorXd& z, double margin) {
    const Eigen::VectorXd g = C * z;
    return ((g - g_lo).array() >= margin * width.array()).all() &&
           ((g_hi - g).array() >= margin * width.array()).all();
  };

  // Start at the unbounded optimum if it lies well inside the box, else at θ = 0 (the centre
  // of the symmetric box from efBounds).
  const Eigen::VectorXd start = feasible(z0, 1e-3) ? z0 : Eigen::VectorXd::Zero(n);
  Ipopt::SmartPtr<detail::ReducedLeastSquares> nlp =
      new detail::ReducedLeastSquares(C, z0, g_lo, g_hi, start);
  auto app = detail::makeIpopt(1e-12, true);
  if (start.size() > 0 && start == z0) {  // warm start at the optimum: a small barrier suffices
    app->Options()->SetStringValue("mu_strategy", "monotone");
    app->Options()->SetNumericValue("mu_init", 1e-6);
  }
  if (app->Initialize("") != Ipopt::Solve_Succeeded)  // "": never read a stray ipopt.opt
    throw IdentificationError("Ipopt failed to initialise");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  BoundedSolution out;
  out.status = detail::ipoptStatusName(status);
  out.iterations = Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  if (!detail::ipoptSucceeded(status))
    throw IdentificationError("Ipopt did not solve the bounded least-squares problem: " + out.status);
  Eigen::VectorXd z = nlp->solution();

  // Active-set polish: min ‖z − z0‖² subject to C_A z = bound_A. Ipopt's iterate names the
  // candidates (within 1e-3 of the width from a bound; complementarity alone is no guide here,
  // the multipliers of weakly determined directions are tiny); a few primal active-set steps
  // then drop constraints whose multiplier has the wrong sign and add violated ones.
  const Eigen::VectorXd g = C * z;
  std::vector<Eigen::Index> active;
  std::vector<double> side;  // +1 lower bound, −1 upper bound
  for (Eigen::Index i = 0; i < C.rows(); ++i) {
    if (g[i] - g_lo[i] <= 1e-3 * width[i]) {
      active.push_back(i);
      side.push_back(1.0);
    } else if (g_hi[i] - g[i] <= 1e-3 * width[i]) {
      active.push_back(i);
      side.push_back(-1.0);
    }
  }
  for (int step = 0; step < 2 * kEfParameterCount; ++step) {
    Eigen::VectorXd candidate = z0;
    Eigen::VectorXd lambda;
    const auto na = static_cast<Eigen::Index>(active.size());
    if (na > 0) {
      Eigen::MatrixXd CA(na, n);
      Eigen::VectorXd tA(na);
      for (Eigen::Index k = 0; k < na; ++k) {
        const Eigen::Index i = active[static_cast<std::size_t>(k)];
        CA.row(k) = C.row(i);
        tA[k] = side[static_cast<std::size_t>(k)] > 0 ? g_lo[i] : g_hi[i];
      }
      candidate = z0 + CA.completeOrthogonalDecomposition().solve(tA - CA * z0);  // projection
      lambda = CA.transpose().completeOrthogonalDecomposition().solve(candidate - z0);
    }
    // Wrong-sign multiplier: that constraint pulls instead of pushing; release it.
    Eigen::Index worst = -1;
    double worst_value = -1e-9 * (lambda.size() ? lambda.norm() : 0.0);
    for (Eigen::Index k = 0; k < na; ++k) {
      const double v = side[static_cast<std::size_t>(k)] * lambda[k];
      if (v < worst_value) {
        worst_value = v;
        worst = k;
      }
    }
    if (worst >= 0) {
      active.erase(active.begin() + worst);
      side.erase(side.begin() + worst);
      continue;
    }
    // Violated constraint: add the worst one.
    const Eigen::VectorXd gc = C * candidate;
    Eigen::Index violated = -1;
    double violation = 1e-9;
    for (Eigen::Index i = 0; i < C.rows(); ++i) {
      const double v = std::max(g_lo[i] - gc[i], gc[i] - g_hi[i]) / width[i];
      if (v > violation) {
        violation = v;
        violated = i;
      }
    }
    if (violated < 0) {
      z = candidate;
      out.polished = true;
      break;
    }
    active.push_back(violated);
    side.push_back(gc[violated] < g_lo[violated] ? 1.0 : -1.0);
  }
  out.theta = theta_of_z * z;
  for (int i = 0; i < kEfParameterCount; ++i) {
    const double w = bounds.hi[i] - bounds.lo[i];
    if (out.theta[i] - bounds.lo[i] <= 1e-7 * w || bounds.hi[i] - out.theta[i] <= 1e-7 * w) ++out.active_bounds;
  }
  return out;
}

}  // namespace magtensor
