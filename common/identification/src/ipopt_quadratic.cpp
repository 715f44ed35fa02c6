// Ipopt call for an unconstrained quadratic with a block-diagonal Hessian (methods.hpp):
//   f(x) = ½ xᵀ H x − gᵀ x,  ∇f = H x − g,  ∇²f = H  (exact, constant).
// Used by the §10 methods, whose problems are quadratic in their (column-scaled) parameters.
#include <coin/IpTNLP.hpp>

#include "ipopt_common.hpp"
#include "methods.hpp"

namespace magtensor::detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class BlockQuadraticNlp : public Ipopt::TNLP {
 public:
  BlockQuadraticNlp(const std::vector<Eigen::MatrixXd>& blocks, const Eigen::VectorXd& g)
      : blocks_(blocks), g_(g), x_(Eigen::VectorXd::Zero(g.size())) {
    Eigen::Index off = 0;
    for (const auto& b : blocks_) {
      offsets_.push_back(off);
      off += b.rows();
    }
  }
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(g_.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = 0;
    for (const auto& b : blocks_) nnz_h_lag += static_cast<Index>(b.rows() * (b.rows() + 1) / 2);
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index, Number*, Number*) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = -1e19;
      xu[i] = 1e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = 0.0;
    return true;
  }
  Eigen::VectorXd hx(const Number* x) const {
    Eigen::VectorXd out(g_.size());
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
      const Eigen::Index o = offsets_[k], r = blocks_[k].rows();
      out.segment(o, r) = blocks_[k] * Eigen::Map<const Eigen::VectorXd>(x + o, r);
    }
    return out;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    f = 0.5 * v.dot(hx(x)) - g_.dot(v);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    Eigen::Map<Eigen::VectorXd>(grad, n) = hx(x) - g_;
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    Index e = 0;
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
      const Eigen::Index o = offsets_[k];
      for (Eigen::Index i = 0; i < blocks_[k].rows(); ++i)
        for (Eigen::Index j = 0; j <= i; ++j, ++e) {
          if (values) values[e] = obj_factor * blocks_[k](i, j);
          else {
            iRow[e] = static_cast<Index>(o + i);
            jCol[e] = static_cast<Index>(o + j);
          }
        }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }
  const Eigen::VectorXd& solution() const { return x_; }

 private:
  const std::vector<Eigen::MatrixXd>& blocks_;
  const Eigen::VectorXd& g_;
  std::vector<Eigen::Index> offsets_;
  Eigen::VectorXd x_;
};

}  // namespace

QuadraticSolution solveBlockQuadratic(const std::vector<Eigen::MatrixXd>& blocks, const Eigen::VectorXd& g) {
  Ipopt::SmartPtr<BlockQuadraticNlp> nlp = new BlockQuadraticNlp(blocks, g);
  auto app = makeIpopt(1e-14, true);
  if (app->Initialize("") != Ipopt::Solve_Succeeded)  // "": never read a stray ipopt.opt
    throw IdentificationError("Ipopt failed to initialise");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  QuadraticSolution out;
  out.status = ipoptStatusName(status);
  out.iterations = Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  if (!ipoptSucceeded(status)) throw IdentificationError("Ipopt did not solve the quadratic problem: " + out.status);
  out.x = nlp->solution();
  return out;
}

}  // namespace magtensor::detail
