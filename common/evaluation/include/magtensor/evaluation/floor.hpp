#pragma once
// Cramér–Rao floor of a calibration (METHOD §10): the Fisher information of the method's
// identification problem (Jacobian at the estimate, noise σ) → predicted standard deviation of
// every parameter, propagated to the compensated tensors of the scored samples, plus their own
// per-sample noise.
#include <optional>
#include <string>
#include <vector>

#include "magtensor/core/calibration.hpp"
#include "magtensor/evaluation/tolles_lawson.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

struct CramerRaoFloor {
  double noise_nT_per_m = 0.0;        // RMS over scored samples of the per-sample noise of Ĝ
  double calibration_nT_per_m = 0.0;  // RMS of the propagated Cramér–Rao term
  double floor_nT_per_m = 0.0;        // √(noise² + calibration²)
  // Predicted standard deviation of every parameter, in the method's own layout:
  //  sensor-level(-eddy): per sensor i, per field row r: A_i(r,:), a_i(r) [, E_i(r,:)] (eddy.hpp);
  //  E/F methods (seed-constraints, uniform-field, joint, ga): the 36 θ of ef_model.hpp;
  //  reference-magnetometer: per sensor 2-4, per field row r: P_i(r,:), q_i(r);
  //  tolles-lawson: per sensor, per field row: the 7 coefficients (1, B', Ḃ') of tolles_lawson.hpp.
  // Empty for methods with no identification (none, truth).
  std::vector<double> parameter_std;
  std::string model;  // which Fisher information was used, and what it does not cover
  int observable = 0;  // parameters (or combinations) the information determines
};

// For every method of evaluationMethods() except "tolles-lawson" (tollesLawsonFloor):
//  "none", "truth": noise only;  "sensor-level"(-eddy): the vector model u = A B' − a (− E d),
//  the information its input holds given attitude and Earth field (§10);
//  "seed-constraints", "uniform-field", "joint": their own linear least-squares rows in the 36
//  E/F parameters (§5, §6), on the subspace the method's rank analysis determines;
//  "ga": no Cramér–Rao bound of its own (a stochastic search of the seed-constraints objective):
//  the floor of that model, said so in `model`;
//  "reference-magnetometer": covariance of its least-squares maps (regressor noise to first order).
// nullopt for a name it does not know.
std::optional<CramerRaoFloor> cramerRaoFloor(const std::string& method, const Calibration& calibration,
                                             const Scenario& scenario,
                                             const std::vector<SimulatedSample>& samples);

// §10 Tolles–Lawson baseline: closed-form covariance of the ridge least squares, with the
// residual noise (I − P_i) n − Q_i ṅ of its rows (white part; the 5-sample correlation of ṅ is
// left out).
CramerRaoFloor tollesLawsonFloor(const TollesLawsonFit& fit, const Scenario& scenario,
                                 const std::vector<SimulatedSample>& samples);

}  // namespace magtensor
