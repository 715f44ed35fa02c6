// Rank analysis of a linear least-squares problem in θ (METHOD §5 "Observability").
#include <cmath>
#include <cstdio>

#include "magtensor/identification/identify.hpp"
#include "magtensor/identification/linear_problem.hpp"

namespace magtensor {

void LinearProblem::append(const LinearProblem& other, double weight) {
  if (other.rows() == 0) return;
  if (rows() == 0) {
    J = weight * other.J;
    y = weight * other.y;
    return;
  }
  Eigen::MatrixXd j(rows() + other.rows(), J.cols());
  j << J, weight * other.J;
  Eigen::VectorXd v(rows() + other.rows());
  v << y, weight * other.y;
  J = std::move(j);
  y = std::move(v);
}

double LinearProblem::residualRms(const EfVector& theta) const {
  if (rows() == 0) return 0.0;
  return std::sqrt((J * theta - y).squaredNorm() / static_cast<double>(rows()));
}

LinearProblem LinearProblem::compressed() const {
  if (rows() <= J.cols()) return *this;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(J);  // column-wise backward stable
  LinearProblem c;
  c.J = qr.matrixQR().topRows(J.cols()).triangularView<Eigen::Upper>();
  c.y = (qr.householderQ().adjoint() * y).head(J.cols());
  return c;
}

RankAnalysis analyseRank(const LinearProblem& p, double tol) {
  const Eigen::Index m = p.rows();
  const Eigen::Index n = p.J.cols();
  if (m == 0 || n == 0) throw IdentificationError("identification problem has no rows (no samples)");
  if (!p.J.allFinite() || !p.y.allFinite())
    throw IdentificationError("identification problem has non-finite entries");

  RankAnalysis a;
  a.parameter_count = static_cast<int>(n);
  a.column_scale.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double norm = p.J.col(i).norm();
    a.column_scale[i] = norm > 0.0 ? 1.0 / norm : 1.0;
  }
  // QR first (cheap for tall J), then the SVD of the small triangular factor.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(p.J * a.column_scale.asDiagonal());
  const Eigen::Index k = std::min(m, n);
  a.r_factor = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  const Eigen::VectorXd qty = qr.householderQ().adjoint() * p.y;
  a.q_factor = qty.head(k);

  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a.r_factor, Eigen::ComputeFullU | Eigen::ComputeFullV);
  a.singular_values = svd.singularValues();
  const double smax = a.singular_values.size() > 0 ? a.singular_values[0] : 0.0;
  int rank = 0;
  for (Eigen::Index i = 0; i < a.singular_values.size(); ++i)
    if (smax > 0.0 && a.singular_values[i] > tol * smax) ++rank;
  a.rank = rank;

  const Eigen::MatrixXd& V = svd.matrixV();
  a.v_determined = V.leftCols(rank);
  a.determined = a.column_scale.asDiagonal() * a.v_determined *
                 a.singular_values.head(rank).cwiseInverse().asDiagonal();
  a.b = svd.matrixU().leftCols(rank).transpose() * a.q_factor;
  a.null_space = a.column_scale.asDiagonal() * V.rightCols(n - rank);
  a.undetermined = a.null_space;
  for (Eigen::Index c = 0; c < a.undetermined.cols(); ++c) a.undetermined.col(c).normalize();
  return a;
}

EfVector RankAnalysis::minimumNorm() const { return determined * b; }

EfVector RankAnalysis::projectDetermined(const EfVector& theta) const {
  const Eigen::VectorXd x = theta.cwiseQuotient(column_scale);
  return column_scale.cwiseProduct(v_determined * (v_determined.transpose() * x));
}

std::vector<std::vector<double>> RankAnalysis::undeterminedList() const {
  std::vector<std::vector<double>> out;
  for (Eigen::Index c = 0; c < undetermined.cols(); ++c)
    out.emplace_back(undetermined.col(c).data(), undetermined.col(c).data() + undetermined.rows());
  return out;
}

std::string minimumNormPinning(const RankAnalysis& a) {
  char ratio[64];
  const auto& sv = a.singular_values;
  std::snprintf(ratio, sizeof ratio, "%.3g",
                (a.rank > 0 && sv[0] > 0.0) ? sv[a.rank - 1] / sv[0] : 0.0);
  if (a.rank == a.parameter_count)
    return "none needed: all " + std::to_string(a.parameter_count) +
           " combinations determined (smallest relative singular value " + ratio + ")";
  char tol[32];
  std::snprintf(tol, sizeof tol, "%.0e", kRankRelativeTolerance);
  return "minimum norm: the " + std::to_string(a.parameter_count - a.rank) +
         " undetermined combinations (right singular vectors of the column-scaled rows with "
         "sigma <= " + tol + " sigma_max, listed in 'undetermined') are fixed at zero in the "
         "column-scaled parameters theta_i*|J_i|; they are not identified";
}

}  // namespace magtensor
