// The paper's genetic algorithm (genetic.hpp), and the `ga` method: the same Ψ and bounds as
// seed-constraints (METHOD §5).
#include "magtensor/identification/genetic.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <stdexcept>

#include "magtensor/identification/bounds.hpp"
#include "methods.hpp"

namespace magtensor {
namespace {

struct Rng {
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::size_t index(std::size_t n) { return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n))); }
  std::mt19937_64 engine;
};

using Chromosome = std::vector<std::uint8_t>;

}  // namespace

GeneticResult geneticMinimise(const std::function<double(const Eigen::VectorXd&)>& objective,
                              const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                              const GeneticOptions& o) {
  if (o.population < 2 || o.bits < 1 || o.bits > 30 || o.generations < 1 ||
      !(o.reproduction > 0.0 && o.reproduction <= 1.0) || !(o.crossover >= 0.0 && o.crossover <= 1.0) ||
      !(o.mutation >= 0.0 && o.mutation <= 1.0))
    throw std::invalid_argument("genetic algorithm: invalid options");
  if (lo.size() != hi.size() || lo.size() == 0 || !((hi - lo).array() > 0.0).all())
    throw std::invalid_argument("genetic algorithm: bounds must satisfy lo < hi");
  const auto nvar = static_cast<std::size_t>(lo.size());
  const std::size_t length = nvar * static_cast<std::size_t>(o.bits);
  const auto pop = static_cast<std::size_t>(o.population);
  const std::size_t nsel = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(o.reproduction * o.population)));
  const double steps = std::ldexp(1.0, o.bits) - 1.0;
  Rng rng(o.seed);

  auto decode = [&](const Chromosome& c) {
    Eigen::VectorXd x(lo.size());
    for (std::size_t v = 0; v < nvar; ++v) {
      std::uint32_t k = 0;
      for (int b = 0; b < o.bits; ++b) k = (k << 1) | c[v * o.bits + b];
      const auto i = static_cast<Eigen::Index>(v);
      x[i] = lo[i] + (hi[i] - lo[i]) * static_cast<double>(k) / steps;
    }
    return x;
  };

  std::vector<Chromosome> chrom(pop, Chromosome(length));
  std::vector<double> value(pop);
  for (auto& c : chrom)
    for (auto& bit : c) bit = rng.uniform() < 0.5 ? 1 : 0;
  GeneticResult best;
  best.objective = std::numeric_limits<double>::infinity();
  auto consider = [&](const Chromosome& c, double f) {
    if (f < best.objective) {
      best.objective = f;
      best.x = decode(c);
    }
  };
  for (std::size_t i = 0; i < pop; ++i) {
    value[i] = objective(decode(chrom[i]));
    consider(chrom[i], value[i]);
  }
  best.evaluations = static_cast<long>(pop);

  std::vector<std::size_t> order(pop);
  std::vector<double> fitness(pop);
  for (int gen = 0; gen < o.generations; ++gen) {
    // Linear ranking (selective pressure 2): the best gets 2, the worst 0.
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return value[a] < value[b]; });
    for (std::size_t p = 0; p < pop; ++p) fitness[order[p]] = 2.0 * static_cast<double>(pop - 1 - p) / static_cast<double>(pop - 1);
    // Stochastic universal sampling of nsel parents, then shuffled.
    const double total = std::accumulate(fitness.begin(), fitness.end(), 0.0);
    const double spacing = total / static_cast<double>(nsel);
    double pointer = rng.uniform() * spacing, cumulative = 0.0;
    std::vector<Chromosome> offspring;
    offspring.reserve(nsel);
    for (std::size_t i = 0, k = 0; k < nsel && i < pop; ++i) {
      cumulative += fitness[i];
      while (k < nsel && pointer < cumulative) {
        offspring.push_back(chrom[i]);
        pointer += spacing;
        ++k;
      }
    }
    while (offspring.size() < nsel) offspring.push_back(chrom[order[0]]);  // rounding at the end
    for (std::size_t i = offspring.size() - 1; i > 0; --i) std::swap(offspring[i], offspring[rng.index(i + 1)]);
    // Single-point crossover of consecutive pairs.
    for (std::size_t i = 0; i + 1 < offspring.size(); i += 2)
      if (rng.uniform() < o.crossover) {
        const std::size_t point = 1 + rng.index(length - 1);
        std::swap_ranges(offspring[i].begin() + static_cast<std::ptrdiff_t>(point), offspring[i].end(),
                         offspring[i + 1].begin() + static_cast<std::ptrdiff_t>(point));
      }
    // Mutation: one random bit of an offspring flipped with probability `mutation`.
    for (auto& c : offspring)
      if (rng.uniform() < o.mutation) c[rng.index(length)] ^= 1;
    // Reinsertion in place of the worst parents.
    for (std::size_t k = 0; k < offspring.size(); ++k) {
      const std::size_t slot = order[pop - 1 - k];
      chrom[slot] = std::move(offspring[k]);
      value[slot] = objective(decode(chrom[slot]));
      consider(chrom[slot], value[slot]);
    }
    best.evaluations += static_cast<long>(nsel);
    best.generations = gen + 1;
  }
  return best;
}

namespace detail {

Calibration genetic(const IdentificationInput& in, const IdentificationOptions& options) {
  const std::string method = "ga";
  requireSamples(in.target_window, 4, method, "target-window");
  requireFinite(in.target_window, "target window");
  const EfBounds bounds = efBounds(in.ranges, in.geometry);
  checkBounds(bounds);
  const LinearProblem problem = seedConstraintRows(in.geometry, in.target_window);
  const RankAnalysis analysis = analyseRank(problem);
  // Ψ(θ) − const = ‖R S⁻¹θ − q‖² (QR of the column-scaled rows: cost independent of samples).
  const Eigen::VectorXd inv_scale = analysis.column_scale.cwiseInverse();
  auto psi = [&](const Eigen::VectorXd& theta) {
    return (analysis.r_factor * theta.cwiseProduct(inv_scale) - analysis.q_factor).squaredNorm();
  };
  GeneticOptions go;
  go.seed = options.seed;
  const GeneticResult r = geneticMinimise(psi, bounds.lo, bounds.hi, go);
  const EfVector theta = analysis.projectDetermined(r.x);

  Calibration cal;
  cal.kind = CalibrationKind::Linearised;
  cal.ef = EfParameters::fromVector(theta);
  fillRank(cal, analysis);
  if (analysis.rank < analysis.parameter_count)
    cal.pinning = "minimum norm: the GA's values along the " +
                  std::to_string(analysis.parameter_count - analysis.rank) +
                  " undetermined combinations (arbitrary: Psi does not depend on them) are removed "
                  "by projecting onto the determined combinations in the column-scaled parameters; "
                  "they are not identified";
  cal.residual_rms = problem.residualRms(theta);
  cal.samples_used = in.target_window.size();
  char status[200];
  std::snprintf(status, sizeof status,
                "ga: %d generations, population %d, %d bits a variable, reproduction %.2g, "
                "crossover %.2g, mutation %.2g, seed %llu, %ld evaluations",
                r.generations, go.population, go.bits, go.reproduction, go.crossover, go.mutation,
                static_cast<unsigned long long>(go.seed), r.evaluations);
  cal.solver_status = status;
  cal.iterations = r.generations;
  return cal;
}

}  // namespace detail
}  // namespace magtensor
