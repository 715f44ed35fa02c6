// Ipopt solver for the bounded linear least-squares problems of every E/F method (see
// bounded_least_squares.hpp). Variables ω (reduced coordinates scaled by ‖b‖, so O(1)):
//   θ = ‖b‖ T ω,   f(ω) = ‖ω‖² − 2 b̂ᵀω  (= (‖J θ − y‖² − const)/‖b‖²),   b̂ = b/‖b‖
//   g_i(ω) = θ_i / s_i ∈ [lo_i/s_i, hi_i/s_i],  s_i = max(|lo_i|, |hi_i|)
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
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }
  const Eigen::VectorXd& solution() const { return x_; }

 private:
  Eigen::MatrixXd C_;
  Eigen::VectorXd b_, g_lo_, g_hi_, start_, x_;
};

}  // namespace
}  // namespace detail

BoundedSolution solveBoundedLeastSquares(const RankAnalysis& a, const EfBounds& bounds) {
  checkBounds(bounds);
  if (a.rank == 0)
    throw IdentificationError("identification problem determines no combination (rank 0)");
  const double bnorm = a.b.norm() > 0.0 ? a.b.norm() : 1.0;
  const Eigen::VectorXd b_hat = a.b / bnorm;
  const Eigen::VectorXd s = bounds.lo.cwiseAbs().cwiseMax(bounds.hi.cwiseAbs());
  const Eigen::MatrixXd C = s.cwiseInverse().asDiagonal() * (bnorm * a.determined);
  const Eigen::VectorXd g_lo = bounds.lo.cwiseQuotient(s), g_hi = bounds.hi.cwiseQuotient(s);

  // Start at the unbounded optimum if it lies well inside the box, else at θ = 0 (the centre
  // of the symmetric box from efBounds).
  const Eigen::VectorXd g0 = C * b_hat;
  const Eigen::VectorXd margin = 1e-3 * (g_hi - g_lo);
  const bool inside = ((g0 - g_lo).array() > margin.array()).all() &&
                      ((g_hi - g0).array() > margin.array()).all();
  const Eigen::VectorXd start = inside ? b_hat : Eigen::VectorXd::Zero(a.rank);

  Ipopt::SmartPtr<detail::ReducedLeastSquares> nlp =
      new detail::ReducedLeastSquares(C, b_hat, g_lo, g_hi, start);
  auto app = detail::makeIpopt(1e-12, true);
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw IdentificationError("Ipopt failed to initialise");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  BoundedSolution out;
  out.status = detail::ipoptStatusName(status);
  out.iterations = Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  if (!detail::ipoptSucceeded(status))
    throw IdentificationError("Ipopt did not solve the bounded least-squares problem: " + out.status);
  out.theta = bnorm * (a.determined * nlp->solution());
  for (int i = 0; i < kEfParameterCount; ++i) {
    const double width = bounds.hi[i] - bounds.lo[i];
    if (out.theta[i] - bounds.lo[i] <= 1e-6 * width || bounds.hi[i] - out.theta[i] <= 1e-6 * width)
      ++out.active_bounds;
  }
  return out;
}

}  // namespace magtensor
