#include "magtensor/localisation/background.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace magtensor {
namespace {

// World mean and spread of the selected samples' mean fields.
BackgroundEstimate summarise(const std::vector<Vec3>& fields, double max_norm) {
  BackgroundEstimate e;
  e.samples = fields.size();
  for (const auto& f : fields) e.field_world += f;
  e.field_world /= static_cast<double>(fields.size());
  if (fields.size() > 1) {
    Vec3 ss = Vec3::Zero();
    for (const auto& f : fields) ss += (f - e.field_world).cwiseAbs2();
    e.spread = (ss / static_cast<double>(fields.size() - 1)).cwiseSqrt();
    e.standard_error = e.spread / std::sqrt(static_cast<double>(fields.size()));
  }
  e.max_gradient_norm_used = max_norm;
  return e;
}

// Least-squares fit of b_body(R) = W·vec(Rᵀ) + c over the selected samples; leaves `e`
// untouched (world-mean model) when the attitudes do not determine the 30 coefficients.
void fitAttitudeModel(const std::vector<const ArrayObservation*>& chosen,
                      const BackgroundOptions& options, BackgroundEstimate& e) {
  if (!options.attitude_model || chosen.size() < std::max<std::size_t>(options.attitude_model_min_samples, 11))
    return;
  const Eigen::Index n = static_cast<Eigen::Index>(chosen.size());
  Eigen::MatrixXd x(n, 10);
  Eigen::MatrixXd y(n, 3);
  for (Eigen::Index k = 0; k < n; ++k) {
    const ArrayObservation& o = *chosen[static_cast<std::size_t>(k)];
    x.row(k).head<9>() = attitudeRegressor(o.pose.attitude).transpose();
    x(k, 9) = 1.0;
    Vec3 mean = Vec3::Zero();
    for (const auto& b : o.fields_body) mean += b / kSensorCount;
    y.row(k) = mean.transpose();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(x);
  qr.setThreshold(1e-6);
  if (qr.rank() < 10) return;  // e.g. a single attitude: world mean only
  const Eigen::MatrixXd coef = qr.solve(y);  // 10 × 3
  e.attitude_coefficients = coef.topRows<9>().transpose();
  e.body_offset = coef.row(9).transpose();
  e.attitude_model_rms_nT = std::sqrt((x * coef - y).squaredNorm() / (3.0 * static_cast<double>(n)));
  e.attitude_model = true;
  Mat3 m = Mat3::Zero();
  for (int b = 0; b < 3; ++b) m += e.attitude_coefficients.block<3, 3>(0, 3 * b) * e.field_world[b];
  const double det = m.determinant();
  if (std::isfinite(det) && det > 0.0) e.sensor_response = m / std::cbrt(det);
}

}  // namespace

Eigen::Matrix<double, 9, 1> attitudeRegressor(const Quat& attitude) {
  const Mat3 rt = attitude.toRotationMatrix().transpose();
  return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(rt.data());
}

Vec3 BackgroundEstimate::bodyField(const Quat& attitude) const {
  if (!attitude_model) return attitude.conjugate() * field_world;
  return attitude_coefficients * attitudeRegressor(attitude) + body_offset;
}

ArrayObservation BackgroundEstimate::correctAbsoluteField(const ArrayObservation& obs) const {
  if (!attitude_model) return obs;
  ArrayObservation out = obs;
  const Vec3 shift = sensor_response.inverse() * (obs.fields_body[0] - body_offset) - obs.fields_body[0];
  for (auto& f : out.fields_body) f += shift;
  return out;
}

Vec3 BackgroundEstimate::correctedWorldField(const Quat& attitude) const {
  if (!attitude_model) return field_world;
  return attitude * (sensor_response.inverse() * (bodyField(attitude) - body_offset));
}

Result<BackgroundEstimate> estimateBackground(const std::vector<ArrayObservation>& observations,
                                              const BackgroundOptions& options) {
  using R = Result<BackgroundEstimate>;
  if (observations.empty()) return R::refused("no background: no samples");
  std::vector<double> norms(observations.size());
  for (std::size_t i = 0; i < observations.size(); ++i)
    norms[i] = observations[i].tensor_body.norm();  // ‖Ĝ‖_F is frame-independent

  std::vector<Vec3> quiet;
  std::vector<const ArrayObservation*> chosen;
  double max_norm = 0.0;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    if (std::isfinite(norms[i]) && norms[i] <= options.max_gradient_norm_nT_per_m) {
      quiet.push_back(meanFieldWorld(observations[i]));
      chosen.push_back(&observations[i]);
      max_norm = std::max(max_norm, norms[i]);
    }
  }
  const std::size_t needed = std::max<std::size_t>(options.min_samples, 1);
  if (quiet.size() >= needed) {
    BackgroundEstimate e = summarise(quiet, max_norm);
    fitAttitudeModel(chosen, options, e);
    std::ostringstream note;
    note << e.samples << " samples with |G| <= " << options.max_gradient_norm_nT_per_m << " nT/m"
         << (e.attitude_model ? ", attitude model" : ", world mean");
    e.note = note.str();
    return R::ok(e);
  }

  const double min_norm = *std::min_element(norms.begin(), norms.end());
  std::ostringstream why;
  why << "no background: " << quiet.size() << " samples with |G| <= "
      << options.max_gradient_norm_nT_per_m << " nT/m, " << needed
      << " needed (smallest |G| " << min_norm << " nT/m)";
  if (options.fallback_quietest == 0) return R::refused(why.str());

  std::vector<std::size_t> order(observations.size());
  std::iota(order.begin(), order.end(), 0);
  const std::size_t n = std::min(options.fallback_quietest, observations.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end(),
                    [&](std::size_t a, std::size_t b) { return norms[a] < norms[b]; });
  std::vector<Vec3> fields;
  std::vector<const ArrayObservation*> quietest;
  for (std::size_t k = 0; k < n; ++k) {
    fields.push_back(meanFieldWorld(observations[order[k]]));
    quietest.push_back(&observations[order[k]]);
  }
  BackgroundEstimate e = summarise(fields, norms[order[n - 1]]);
  fitAttitudeModel(quietest, options, e);
  e.fallback = true;
  std::ostringstream note;
  note << "fallback: the " << n << " quietest samples (|G| up to " << e.max_gradient_norm_used
       << " nT/m), none below " << options.max_gradient_norm_nT_per_m << " nT/m"
       << (e.attitude_model ? ", attitude model" : ", world mean");
  e.note = note.str();
  return R::ok(e);
}

bool BackgroundAccumulator::add(const ArrayObservation& obs) {
  const double norm = obs.tensor_body.norm();
  if (!std::isfinite(norm) || norm > options_.max_gradient_norm_nT_per_m) return false;
  const Vec3 f = meanFieldWorld(obs);
  if (!f.allFinite()) return false;
  ++n_;
  const Vec3 delta = f - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta.cwiseProduct(f - mean_);
  max_norm_ = std::max(max_norm_, norm);
  return true;
}

Result<BackgroundEstimate> BackgroundAccumulator::estimate() const {
  const std::size_t needed = std::max<std::size_t>(options_.min_samples, 1);
  if (n_ < needed) {
    std::ostringstream why;
    why << "no background yet: " << n_ << " of " << needed << " samples with |G| <= "
        << options_.max_gradient_norm_nT_per_m << " nT/m";
    return Result<BackgroundEstimate>::refused(why.str());
  }
  BackgroundEstimate e;
  e.field_world = mean_;
  e.samples = n_;
  if (n_ > 1) {
    e.spread = (m2_ / static_cast<double>(n_ - 1)).cwiseSqrt();
    e.standard_error = e.spread / std::sqrt(static_cast<double>(n_));
  }
  e.max_gradient_norm_used = max_norm_;
  std::ostringstream note;
  note << n_ << " samples with |G| <= " << options_.max_gradient_norm_nT_per_m << " nT/m";
  e.note = note.str();
  return Result<BackgroundEstimate>::ok(e);
}

void BackgroundAccumulator::reset() {
  n_ = 0;
  mean_.setZero();
  m2_.setZero();
  max_norm_ = 0.0;
}

}  // namespace magtensor
