// The paper's genetic algorithm: deterministic for a seed, and it actually minimises.
#include <gtest/gtest.h>

#include "magtensor/identification/genetic.hpp"
#include "magtensor/identification/identify.hpp"
#include "magtensor/identification/linear_problem.hpp"
#include "test_support.hpp"

namespace magtensor::test {
namespace {

TEST(GeneticAlgorithm, FindsTheMinimumOfAQuadraticToTheGrid) {
  const Eigen::VectorXd c = (Eigen::VectorXd(5) << 0.3, -0.7, 0.05, 0.9, -0.2).finished();
  auto f = [&](const Eigen::VectorXd& x) { return (x - c).squaredNorm(); };
  GeneticOptions o;
  o.generations = 1500;
  const GeneticResult r = geneticMinimise(f, Eigen::VectorXd::Constant(5, -1.0), Eigen::VectorXd::Constant(5, 1.0), o);
  EXPECT_LT((r.x - c).cwiseAbs().maxCoeff(), 0.01);  // grid step is 2/1023
  EXPECT_EQ(r.generations, 1500);
  EXPECT_EQ(r.evaluations, 50 + 1500L * 45);
}

TEST(GeneticAlgorithm, SameSeedSameResultOtherSeedOtherResult) {
  Random rng(51);
  const Array array(rightAngle(1.0), rng, paperRanges());
  IdentificationInput in{array.geometry, {}, {}, {}, kEarth, paperRanges(), 0.0, {}};
  for (int s = 0; s < 30; ++s)
    in.target_window.push_back(efModelSample(array.geometry, array.trueEf(),
                                             kEarth + Vec3(rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4)),
                                             randomSymmetricTraceless(rng, 500.0)));
  IdentificationOptions o1, o2;
  o1.seed = 1;
  o2.seed = 2;
  const Calibration a = identify("ga", in, o1), b = identify("ga", in, o1), c = identify("ga", in, o2);
  EXPECT_EQ(a.ef.toVector(), b.ef.toVector());
  EXPECT_NE(a.ef.toVector(), c.ef.toVector());
  EXPECT_EQ(a.rank, 16);
  // It fits Ψ, if coarsely (10-bit grid over the bounds): the residual is a fraction of the
  // uncorrected one.
  const LinearProblem p = seedConstraintRows(array.geometry, in.target_window);
  EXPECT_LT(a.residual_rms, 0.25 * p.residualRms(EfVector::Zero()));
}

}  // namespace
}  // namespace magtensor::test
