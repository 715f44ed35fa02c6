#pragma once
// The paper's genetic algorithm (METHOD §5), kept as a baseline for accuracy and time.
// Binary coding (bits per variable), linear-ranking fitness, stochastic universal sampling of
// reproduction·population parents (generation gap), single-point crossover of consecutive pairs
// with probability `crossover`, mutation, and reinsertion of the offspring in place of the
// worst individuals (so the best (1 − reproduction)·population survive: elitism).
// Reading of the paper's "mutation 0.8": the probability that an offspring has one random bit
// flipped. Read per bit it would flip 80 % of every chromosome and turn the search into random
// sampling. Deterministic for a given seed (mt19937_64 with a portable [0,1) transform).
#include <cstdint>
#include <functional>

#include <Eigen/Dense>

namespace magtensor {

struct GeneticOptions {
  int population = 50;
  int bits = 10;
  double reproduction = 0.9;
  double crossover = 0.8;
  double mutation = 0.8;
  // Not in the paper. Chosen on the reference pass (paper.xml, seeds 1 and 2): from 3000 to
  // 12000 generations the compensation result moves by < 1.1 percentage points (residual
  // 82.5-83.6 % of the uncompensated error) while Ψ still creeps down on the 10-bit grid;
  // 3000 generations are 1.35e5 evaluations, ~0.13 s on this machine.
  int generations = 3000;
  std::uint64_t seed = 1;
};

struct GeneticResult {
  Eigen::VectorXd x;  // best individual, decoded
  double objective = 0.0;
  int generations = 0;
  long evaluations = 0;
};

// Minimises `objective` over lo ≤ x ≤ hi (each variable coded on `bits` bits, grid of
// 2^bits − 1 steps across its interval).
GeneticResult geneticMinimise(const std::function<double(const Eigen::VectorXd&)>& objective,
                              const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                              const GeneticOptions& options);

}  // namespace magtensor
