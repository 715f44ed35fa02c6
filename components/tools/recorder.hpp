#pragma once
// Recorder logic, DDS-free: collects tensors and calibrations as they crossed DDS, checks
// sequence completeness, recomputes the offline result for the same samples (the
// magtensor-eval path: simulate, compensatedTensor()) and scores the DDS tensors (§7).
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "magtensor/core/calibration.hpp"
#include "magtensor/core/metrics.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

std::string csvField(const std::string& v);  // RFC 4180 quoting when needed

struct RecordedTensor {
  std::uint64_t sequence = 0;
  std::int64_t source_timestamp_ns = 0;
  Mat3 raw = Mat3::Zero();
  bool valid = false;
  Mat3 compensated = Mat3::Zero();
  Vec3 field = Vec3::Zero();
  std::uint64_t version = 0;
  std::string method;
};

struct RecordedCalibration {
  Calibration calibration;
  std::string identifier;
};

struct SequenceReport {
  std::size_t distinct = 0, duplicates = 0, missing = 0;  // missing within [0, expected)
};

struct VerifyReport {
  std::size_t checked = 0;          // valid tensors recomputed offline
  std::size_t unverifiable = 0;     // valid tensors whose calibration version never arrived
  double max_abs_diff_compensated = 0.0;  // nT/m
  double max_abs_diff_raw = 0.0;
};

class Recorder {
 public:
  void addTensor(const RecordedTensor& t);
  void addCalibration(const Calibration& c, const std::string& identifier);

  const std::vector<RecordedTensor>& tensors() const { return tensors_; }
  const std::map<std::uint64_t, RecordedCalibration>& calibrations() const { return calibrations_; }
  // Distinct sequences, optionally counting only valid tensors of at least `min_version`.
  std::size_t distinctSequences(std::uint64_t min_version = 0) const;
  SequenceReport sequences(std::size_t expected) const;
  std::map<std::uint64_t, std::size_t> versions() const;  // version -> tensors (0 = invalid)

  // Offline recomputation on the scenario's simulated samples (by sequence = sample index).
  VerifyReport verify(const Scenario& scenario, const std::vector<SimulatedSample>& samples) const;
  // §7 score of the DDS tensors of the scenario's score range compensated with `version`,
  // against G_ideal. `scored` receives the number of samples found.
  CompensationScore score(const Scenario& scenario, const std::vector<SimulatedSample>& samples,
                          std::uint64_t version, std::size_t& scored) const;

  static std::string csvHeader();
  static std::string csvLine(const RecordedTensor& t);

 private:
  std::vector<RecordedTensor> tensors_;
  std::map<std::uint64_t, RecordedCalibration> calibrations_;
};

}  // namespace magtensor
