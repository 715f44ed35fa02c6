// Cramér–Rao floor (METHOD §10). With Ĝ = Σ_i B̂_i c_iᵀ (c_(j+1) = row j of A⁻¹,
// c_1 = −Σ_j row j), B̂_i[r] = x_iᵀ θ_(i,r) and the identification rows u_s[r] = x_(i,s)ᵀ θ_(i,r)
// + noise of variance σ², the Fisher information of θ_(i,r) is N_i/σ² (N_i = Σ_s x xᵀ) for every
// r, sensors and rows independent. At a scored sample k:
//   E‖δĜ_k‖² (calibration) = 3 σ² Σ_i ‖c_i‖² x_(i,k)ᵀ N_i⁻¹ x_(i,k)
//   E‖δĜ_k‖² (its own noise) = σ² Σ_i ‖A_i‖_F² ‖c_i‖²
// (the eddy filter's own noise, ~|E|/Δt ≈ 1 % of it, is left out).
// The E/F methods, reference-magnetometer and Tolles–Lawson follow further down.
#include "magtensor/evaluation/floor.hpp"

#include <cmath>

#include "magtensor/identification/bounds.hpp"
#include "magtensor/identification/linear_problem.hpp"

#include "magtensor/core/geometry.hpp"
#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/identification/eddy.hpp"

namespace magtensor {

namespace {

// Differencing weights c_i of Ĝ = Σ_i B̂_i c_iᵀ (§2 eq. 7) and their squared norms.
struct Differencing {
  std::array<Vec3, kSensorCount> c;
  std::array<double, kSensorCount> c2{};
};
Differencing differencing(const Scenario& scenario) {
  const Mat3 ainv = Tetrahedron(scenario.nominalPositions()).edgesInverse();
  Differencing d;
  d.c[0] = Vec3::Zero();
  for (int j = 0; j < 3; ++j) {
    d.c[static_cast<std::size_t>(j + 1)] = ainv.row(j).transpose();
    d.c[0] -= ainv.row(j).transpose();
  }
  for (int i = 0; i < kSensorCount; ++i) d.c2[i] = d.c[i].squaredNorm();
  return d;
}

std::vector<SimulatedSample> scored(const Scenario& scenario, const std::vector<SimulatedSample>& samples) {
  const SampleRange& score = scenario.evaluation.score;
  return selectRange(scenario, samples, {score.segment, score.first, score.count});
}

double rootMean(double sum, std::size_t n) { return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(n, 1))); }

void finish(CramerRaoFloor& f) {
  f.floor_nT_per_m = std::hypot(f.noise_nT_per_m, f.calibration_nT_per_m);
}

// ---- E/F methods (§4-§6) ------------------------------------------------------------------
// Their rows are y = T·raw (T constant: entries of G' = Σ_i B'_i c_iᵀ, or §5's antisymmetric
// differences and trace of them) against J(B'_1)·θ, so the noise of a sample's rows has the
// covariance σ² T Tᵀ (B'_1's own noise in J is left out: it enters multiplied by E, ~1e-3/m).
// Each method solves its rows by unweighted least squares on the subspace its rank analysis
// determines (linear_problem.hpp: θ̂ = D Dᵀ Jᵀy, D = `determined`), so
//   Cov θ̂ = D Dᵀ (Σ_s J_sᵀ σ² T Tᵀ J_s) D Dᵀ.
// Because every row of a sample has the same regressor (B'_1, 1) (Kronecker structure,
// J_s = L ⊗ (B'_1ᵀ, 1)), unweighted least squares equals generalised least squares (identical
// regressors, Kruskal's theorem), so this is the Cramér–Rao bound restricted to the observable
// combinations (the pseudo-inverse of the Fisher information); the undetermined combinations
// (§5: 20 of 36 for the paper's constraints) are pinned, which is bias, not variance, and no
// floor can show it. Bounds the estimate sits on (within 1e-7 of their interval, as the solver
// counts them) hold those parameters: the information is then that of the face they leave (the
// determined combinations that keep them fixed), the active set taken as fixed.

// T of a row builder: rows of one sample as a function of the 12 raw components.
Eigen::MatrixXd rowNoiseMap(const Tetrahedron& geo, LinearProblem (*rows)(const Tetrahedron&, const std::vector<SensorVectors>&)) {
  SensorVectors zero;
  for (auto& v : zero) v.setZero();
  const Eigen::Index m = rows(geo, {zero}).rows();
  Eigen::MatrixXd T(m, 3 * kSensorCount);
  for (int i = 0; i < kSensorCount; ++i)
    for (int c = 0; c < 3; ++c) {
      SensorVectors e = zero;
      e[i][c] = 1.0;
      T.col(3 * i + c) = rows(geo, {e}).y;
    }
  return T;
}

// Σ_s J_sᵀ (T Tᵀ) J_s (per unit σ²) of a block of rows.
Eigen::MatrixXd noiseInformation(const LinearProblem& p, const Eigen::MatrixXd& T) {
  const Eigen::MatrixXd V = T * T.transpose();
  const Eigen::Index m = T.rows();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(kEfParameterCount, kEfParameterCount);
  for (Eigen::Index s = 0; s + m <= p.J.rows(); s += m) {
    const auto Js = p.J.middleRows(s, m);
    out.noalias() += Js.transpose() * V * Js;
  }
  return out;
}

CramerRaoFloor efFloor(const std::string& method, const Calibration& cal, const Scenario& scenario,
                       const std::vector<SimulatedSample>& samples) {
  const IdentificationInput in = identificationInput(scenario, samples);
  const Tetrahedron& geo = in.geometry;
  const bool seed = method == "seed-constraints" || method == "ga";
  const bool manoeuvre = method == "uniform-field" || method == "joint";
  const bool window = seed || method == "joint";
  LinearProblem m_rows, w_rows, problem;
  if (manoeuvre) m_rows = uniformFieldRows(geo, in.manoeuvre);
  if (window) w_rows = seedConstraintRows(geo, in.target_window);
  double weight = 1.0;  // of the window rows
  if (method == "joint") {
    weight = jointWeights(m_rows, w_rows).window_weight;
    problem = m_rows.compressed();
    problem.append(w_rows, weight);
  } else {
    problem = manoeuvre ? m_rows : w_rows;
  }
  const RankAnalysis rank = analyseRank(problem);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(kEfParameterCount, kEfParameterCount);
  if (manoeuvre) info += noiseInformation(m_rows, rowNoiseMap(geo, uniformFieldRows));
  if (window) info += std::pow(weight, 4) * noiseInformation(w_rows, rowNoiseMap(geo, seedConstraintRows));
  // Active bounds (not for ga: its floor is the model's, whatever its search ended on).
  std::vector<int> active;
  if (method != "ga" && cal.kind == CalibrationKind::Linearised) {
    const EfBounds bounds = efBounds(in.ranges, geo);
    const EfVector theta = cal.ef.toVector();
    for (int k = 0; k < kEfParameterCount; ++k) {
      const double width = bounds.hi[k] - bounds.lo[k];
      if (theta[k] - bounds.lo[k] <= 1e-7 * width || bounds.hi[k] - theta[k] <= 1e-7 * width) active.push_back(k);
    }
  }
  // Reduced coordinates w (θ = D w, objective ‖w − b‖², Cov b = σ² Dᵀ info D); on the face,
  // ŵ moves only in Z = null(D rows of the active parameters): Cov ŵ = Π Cov b Π.
  Eigen::MatrixXd Pi = Eigen::MatrixXd::Identity(rank.rank, rank.rank);
  if (!active.empty()) {
    Eigen::MatrixXd C(static_cast<Eigen::Index>(active.size()), rank.rank);
    for (std::size_t a = 0; a < active.size(); ++a) C.row(static_cast<Eigen::Index>(a)) = rank.determined.row(active[a]);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(C);
    const Eigen::MatrixXd Z = lu.kernel();
    Pi = Z.cols() > 0 && lu.rank() < rank.rank ? Eigen::MatrixXd(Z * (Z.transpose() * Z).ldlt().solve(Z.transpose()))
                                               : Eigen::MatrixXd::Zero(rank.rank, rank.rank);
  }
  const Eigen::MatrixXd DPi = rank.determined * Pi;
  const double sigma2 = scenario.noise_nT * scenario.noise_nT;
  const Eigen::MatrixXd cov = sigma2 * DPi * (rank.determined.transpose() * info * rank.determined) * DPi.transpose();

  CramerRaoFloor f;
  f.observable = static_cast<int>(std::lround(Pi.trace()));
  for (int k = 0; k < kEfParameterCount; ++k) f.parameter_std.push_back(std::sqrt(std::max(cov(k, k), 0.0)));
  // Scored tensor: Ĝ = G' − D(θ̂; B'_1): its own noise is that of G' (as uncompensated), and
  // the calibration term tr(X_k Cov X_kᵀ), X_k the 9 rows ∂D_jk/∂θ at the sample's B'_1.
  const Differencing d = differencing(scenario);
  double noise2 = 0.0;
  for (int i = 0; i < kSensorCount; ++i) noise2 += 3.0 * d.c2[i];
  f.noise_nT_per_m = std::sqrt(sigma2 * noise2);
  double cal2 = 0.0;
  const auto range = scored(scenario, samples);
  for (const auto& x : range) {
    Eigen::Matrix<double, 9, kEfParameterCount> X;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) X.row(3 * j + k) = errorEntryRow(j, k, x.sample.raw[0]);
    cal2 += (X * cov * X.transpose()).trace();
  }
  f.calibration_nT_per_m = rootMean(cal2, range.size());
  finish(f);
  std::string observed = std::to_string(rank.rank) + " of 36 combinations observable";
  if (!active.empty())
    observed += ", " + std::to_string(active.size()) + " parameters held by active bounds leave " +
                std::to_string(f.observable) + " free";
  if (method == "uniform-field")
    f.model = "E/F rows of the uniform-field manoeuvre, G' = D (METHOD 6): least squares = Cramer-Rao (" + observed + ")";
  else if (method == "joint")
    f.model = "E/F rows of manoeuvre and target window, window weighted as the method does (METHOD 6): covariance of that "
              "weighted least squares, noise only (" + observed + "; the window's model error is bias, not in it)";
  else
    f.model = std::string(method == "ga" ? "ga has no Cramer-Rao bound of its own (stochastic search of the same objective): "
                                           "floor of the seed-constraints model, no bound held. " : "") +
              "E/F constraint rows (METHOD 5, antisymmetric part and trace of D): Cramer-Rao on the observable "
              "subspace only (" + observed + "; the pinned rest is bias, not in the floor)";
  return f;
}

// ---- reference-magnetometer (§6) ----------------------------------------------------------
// Per sensor i = 2..4, per field row r: B'_1[r] = x_iᵀ θ_(i,r), x_i = (B'_i, 1), by least
// squares: δθ_(i,r) = N_i⁻¹ X_iᵀ (n_1[r] − P_i[r,:] n_i) (regressor noise to first order; its
// attenuation bias, σ²/var B' ~ 1e-10, is left out). Sensor 1's noise is common to all three
// maps, so
//   Cov(θ_(i,r), θ_(j,r)) = σ² N_i⁻¹ X_iᵀX_j N_j⁻¹ + δ_ij σ² ‖P_i[r,:]‖² N_i⁻¹.
// An errors-in-variables problem: this is the covariance of its estimate, not a Cramér–Rao
// bound of that problem.
CramerRaoFloor referenceMagnetometerFloor(const Calibration& cal, const Scenario& scenario,
                                          const std::vector<SimulatedSample>& samples) {
  const IdentificationInput in = identificationInput(scenario, samples);
  const double sigma2 = scenario.noise_nT * scenario.noise_nT;
  const Differencing d = differencing(scenario);
  const auto n = static_cast<Eigen::Index>(in.manoeuvre.size());
  std::array<Eigen::MatrixXd, kSensorCount> X;
  std::array<Eigen::Matrix4d, kSensorCount> Ninv;
  for (int i = 1; i < kSensorCount; ++i) {
    X[i].resize(n, 4);
    for (Eigen::Index s = 0; s < n; ++s) X[i].row(s) << in.manoeuvre[static_cast<std::size_t>(s)][i].transpose(), 1.0;
    Ninv[i] = (X[i].transpose() * X[i]).inverse();
  }
  // Per unit σ²: common part K_ij = N_i⁻¹ X_iᵀX_j N_j⁻¹ (the same for every row r).
  std::array<std::array<Eigen::Matrix4d, kSensorCount>, kSensorCount> K;
  for (int i = 1; i < kSensorCount; ++i)
    for (int j = 1; j < kSensorCount; ++j) K[i][j] = Ninv[i] * (X[i].transpose() * X[j]) * Ninv[j];

  CramerRaoFloor f;
  f.observable = 12 * (kSensorCount - 1);
  for (int i = 1; i < kSensorCount; ++i)
    for (int r = 0; r < 3; ++r) {
      const double own = cal.sensors[i].M.row(r).squaredNorm();
      for (int k = 0; k < 4; ++k) f.parameter_std.push_back(std::sqrt(sigma2 * (K[i][i](k, k) + own * Ninv[i](k, k))));
    }
  double noise2 = 0.0;  // B̂_1 = B'_1, B̂_i = P_i B'_i + q_i
  for (int i = 0; i < kSensorCount; ++i) noise2 += cal.sensors[i].M.squaredNorm() * d.c2[i];
  f.noise_nT_per_m = std::sqrt(sigma2 * noise2);
  double cal2 = 0.0;
  const auto range = scored(scenario, samples);
  for (const auto& x : range) {
    std::array<Eigen::Vector4d, kSensorCount> xk;
    for (int i = 1; i < kSensorCount; ++i) xk[i] << x.sample.raw[i], 1.0;
    double v = 0.0;
    for (int i = 1; i < kSensorCount; ++i) {
      for (int j = 1; j < kSensorCount; ++j) v += 3.0 * d.c[i].dot(d.c[j]) * xk[i].dot(K[i][j] * xk[j]);
      v += d.c2[i] * cal.sensors[i].M.squaredNorm() * xk[i].dot(Ninv[i] * xk[i]);
    }
    cal2 += sigma2 * v;
  }
  f.calibration_nT_per_m = rootMean(cal2, range.size());
  finish(f);
  f.model = "affine maps of sensors 2-4 onto sensor 1 (METHOD 6): covariance of their least squares with both sides' "
            "noise (errors in variables, to first order; not a Cramer-Rao bound of that problem); sensor 1's own "
            "errors are bias, not in the floor";
  return f;
}

}  // namespace

std::optional<CramerRaoFloor> cramerRaoFloor(const std::string& method, const Calibration& cal,
                                             const Scenario& scenario,
                                             const std::vector<SimulatedSample>& samples) {
  if (method == "seed-constraints" || method == "uniform-field" || method == "joint" || method == "ga")
    return efFloor(method, cal, scenario, samples);
  if (method == "reference-magnetometer") return referenceMagnetometerFloor(cal, scenario, samples);
  const bool eddy = method == "sensor-level-eddy";
  const bool affine = method == "sensor-level" || eddy;
  if (!affine && method != "none" && method != "truth") return std::nullopt;
  const double sigma = scenario.noise_nT;
  const std::array<double, kSensorCount> c2 = differencing(scenario).c2;

  CramerRaoFloor f;
  double noise2 = 0.0;
  for (int i = 0; i < kSensorCount; ++i)
    noise2 += (affine ? cal.sensors[i].M.squaredNorm() : 3.0) * c2[static_cast<std::size_t>(i)];
  noise2 *= sigma * sigma;
  f.noise_nT_per_m = std::sqrt(noise2);
  if (!affine) {
    f.model = "per-sample noise only (no identification)";
    f.floor_nT_per_m = f.noise_nT_per_m;
    return f;
  }

  // Normal matrices of the identification rows (the eddy design has them; for sensor-level the
  // (B', −1) block of the same sums over every manoeuvre sample).
  const IdentificationInput in = identificationInput(scenario, samples);
  const int p = eddy ? 7 : 4;
  std::array<Eigen::MatrixXd, kSensorCount> inv;
  if (eddy) {
    const EddyDesign d = eddyDesign(in, method);
    for (int i = 0; i < kSensorCount; ++i) inv[i] = Eigen::MatrixXd(d.normal[i]).inverse();
  } else {
    for (int i = 0; i < kSensorCount; ++i) {
      Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
      for (const auto& s : in.manoeuvre) {
        Eigen::Vector4d x;
        x << s[i], -1.0;
        N += x * x.transpose();
      }
      inv[i] = Eigen::MatrixXd(N).inverse();
    }
  }
  for (int i = 0; i < kSensorCount; ++i)
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < p; ++k) f.parameter_std.push_back(sigma * std::sqrt(inv[i](k, k)));

  // Scored samples, with the rate estimate the compensation itself uses.
  const SampleRange& score = scenario.evaluation.score;
  const std::size_t warm_up = cal.hasEddy() ? score.first : 0;
  const auto range = selectRange(scenario, samples, {score.segment, score.first - warm_up, score.count + warm_up});
  EddyFilter filter;
  double cal2 = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < range.size(); ++k) {
    const auto& raw = range[k].sample.raw;
    if (cal.hasEddy()) filter.correct(cal, raw, range[k].sample.sequence);
    if (k < warm_up) continue;
    double v = 0.0;
    for (int i = 0; i < kSensorCount; ++i) {
      Eigen::VectorXd x(p);
      x.head<3>() = raw[i];
      x[3] = -1.0;
      if (eddy) x.tail<3>() = -filter.lastDerivative();
      v += c2[static_cast<std::size_t>(i)] * x.dot(inv[i] * x);
    }
    cal2 += 3.0 * sigma * sigma * v;
    ++n;
  }
  f.calibration_nT_per_m = std::sqrt(cal2 / static_cast<double>(std::max<std::size_t>(n, 1)));
  f.floor_nT_per_m = std::sqrt(noise2 + f.calibration_nT_per_m * f.calibration_nT_per_m);
  f.observable = kSensorCount * 3 * p;
  f.model = eddy ? "vector model with eddy terms: u = A B' - a - E d (7 parameters a field row)"
                 : "vector model u = A B' - a (4 parameters a field row), attitude and Earth field known";
  return f;
}

// ---- Tolles–Lawson (§10) ------------------------------------------------------------------
// Row r of sensor i's fit: y[r] = B'_i[r] − u[r] against xᵀθ_(i,r), x = (1, B'_i, Ḃ'_i) taken
// from the noisy reading, so the row's noise is ((I − P_i) n − Q_i ṅ)[r] (P_i, Q_i the fitted
// induced and eddy blocks): variance σ²(‖a_r‖² + κ‖Q_r‖² − 2 w_0/Δt a_r·Q_r), a_r = e_r − P_i[r,:],
// κ = Σ w_j²/Δt² (same-sample correlation kept, the correlation across the 5 samples of ṅ left
// out). Its estimate has the closed-form covariance σ_r² · unit_covariance (tolles_lawson.hpp);
// sensors are independent (own reading, noise-free navigation reference), so at a scored sample
//   E‖δĜ_k‖² = Σ_i ‖c_i‖² Σ_r σ_(i,r)² x_(i,k)ᵀ K_i x_(i,k),   own noise Σ_i ‖c_i‖² Σ_r σ_(i,r)².
// The ridge bias (λ = 1e-6) is left out.
CramerRaoFloor tollesLawsonFloor(const TollesLawsonFit& fit, const Scenario& scenario,
                                 const std::vector<SimulatedSample>& samples) {
  const double sigma2 = scenario.noise_nT * scenario.noise_nT;
  const double dt = fit.sample_period_s;
  const auto& w = backwardDifferenceWeights(kEddyDerivativeOrder);
  double kappa = 0.0;
  for (double x : w) kappa += x * x;
  kappa /= dt * dt;
  const Differencing d = differencing(scenario);
  std::array<Vec3, kSensorCount> row_var;  // σ_(i,r)²
  CramerRaoFloor f;
  f.observable = kSensorCount * 21;
  double noise2 = 0.0;
  for (int i = 0; i < kSensorCount; ++i) {
    const Mat3 P = fit.coefficients[i].middleRows<3>(1).transpose();
    const Mat3 Q = fit.coefficients[i].bottomRows<3>().transpose();
    for (int r = 0; r < 3; ++r) {
      const Vec3 a = Vec3::Unit(r) - P.row(r).transpose();
      row_var[i][r] = sigma2 * (a.squaredNorm() + kappa * Q.row(r).squaredNorm() - 2.0 * w[0] / dt * a.dot(Q.row(r).transpose()));
      for (int k = 0; k < 7; ++k) f.parameter_std.push_back(std::sqrt(row_var[i][r] * fit.unit_covariance[i](k, k)));
    }
    noise2 += d.c2[i] * row_var[i].sum();
  }
  f.noise_nT_per_m = std::sqrt(noise2);
  // The compensation runs from the start of the scored segment (evaluation.cpp); so do the rates.
  const SampleRange& score = scenario.evaluation.score;
  const auto range = selectRange(scenario, samples, {score.segment, 0, score.first + score.count});
  std::vector<SensorVectors> raw;
  for (const auto& x : range) raw.push_back(x.sample.raw);
  const auto x = tollesLawsonRegressors(raw, dt);
  double cal2 = 0.0;
  for (std::size_t k = score.first; k < x.size(); ++k)
    for (int i = 0; i < kSensorCount; ++i)
      cal2 += d.c2[i] * row_var[i].sum() * x[k][i].dot(fit.unit_covariance[i] * x[k][i]);
  f.calibration_nT_per_m = rootMean(cal2, x.size() - std::min<std::size_t>(score.first, x.size()));
  finish(f);
  f.model = "Tolles-Lawson rows per sensor (METHOD 10): closed-form covariance of the ridge least squares, row noise "
            "(I - P) n - Q dn/dt of its own-reading regressors";
  return f;
}

}  // namespace magtensor
