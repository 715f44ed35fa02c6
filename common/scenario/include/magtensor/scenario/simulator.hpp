#pragma once
// Forward model: body-frame readings of all four sensors, with their errors and seeded white
// noise, and the truth beside every sample.
#include <cstdint>
#include <random>
#include <vector>

#include "magtensor/core/geometry.hpp"
#include "magtensor/scenario/scenario.hpp"

namespace magtensor {

// Portable seeded generator: mt19937_64 with our own normal transform, so a seed gives the
// same data with any standard library.
struct Random {
  explicit Random(std::uint64_t seed) : engine(seed) {}
  double uniform(double lo, double hi);
  double normal();  // N(0, 1), Box-Muller
  std::mt19937_64 engine;
  bool has_spare = false;
  double spare = 0.0;
};

// One acquisition: what the instrument and the navigation system deliver.
struct RawSample {
  std::uint32_t array_id = 0;
  std::uint64_t sequence = 0;
  std::int64_t timestamp_ns = 0;
  Phase phase = Phase::Unspecified;
  Pose pose;            // navigation state (world frame)
  SensorVectors raw;    // body-frame readings B'_i (nT)
};

// What only a simulator knows.
struct SampleTruth {
  Mat3 gradient_centroid = Mat3::Zero();  // analytic G at the nominal centroid, body frame (nT/m)
  Mat3 gradient_ideal = Mat3::Zero();     // error-free instrument output (§2), body frame
  SensorVectors fields;                   // true field at each sensor's actual position, body frame
  Vec3 centroid_world = Vec3::Zero();
  std::vector<Dipole> targets;            // world frame
  // §10 (zero / empty without a vehicle): the vehicle's field at each sensor, and each source's
  // ambient field and its rate (body frame, nT and nT/s; at the sources even for
  // response="uniform", whose vehicle_fields use each sensor's own ambient field instead).
  SensorVectors vehicle_fields{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  std::vector<Vec3> source_ambient;
  std::vector<Vec3> source_rates;
};

struct SimulatedSample {
  RawSample sample;
  SampleTruth truth;
  std::size_t segment_index = 0;
  std::size_t index_in_segment = 0;
};

class Simulator {
 public:
  explicit Simulator(const Scenario& scenario);
  // All samples of all segments, in order. Same seed, same output.
  std::vector<SimulatedSample> run() const;

  const Tetrahedron& geometry() const { return geometry_; }  // nominal positions
  const std::array<SensorResponse, kSensorCount>& responses() const { return responses_; }

 private:
  Scenario scenario_;
  Tetrahedron geometry_;
  std::array<SensorResponse, kSensorCount> responses_;
};

// Samples [first, first+count) of a named segment, from a full run.
std::vector<SimulatedSample> selectRange(const Scenario& scenario,
                                         const std::vector<SimulatedSample>& all,
                                         const SampleRange& range);

}  // namespace magtensor
