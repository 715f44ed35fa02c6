#pragma once
// Recorder logic, DDS-free: collects tensors and calibrations as they crossed DDS, checks
// sequence completeness, recomputes the offline result for the same samples (the
// magtensor-eval path: simulate, compensatedTensor()) and scores the DDS tensors (§7).
#include <map>
#include <optional>
#include <unordered_set>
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
  std::int64_t received_ns = 0;  // wall clock when the recorder took it (same clock as source_timestamp_ns)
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

// A jump in the sequence numbers received: [first_missing, first_missing + missing).
struct SequenceGap {
  std::uint64_t first_missing = 0;
  std::uint64_t missing = 0;
};

// Per sample O(1) (amortised): the completeness counters are kept as tensors arrive, so a
// recorder polling them costs the same at the millionth tensor as at the first.
class Recorder {
 public:
  // min_version: distinctSequences() counts only valid tensors of at least this version.
  explicit Recorder(std::uint64_t min_version = 0) : min_version_(min_version) {}
  // Returns the gap this tensor reveals (its sequence is past the next expected one).
  std::optional<SequenceGap> addTensor(const RecordedTensor& t);
  void addCalibration(const Calibration& c, const std::string& identifier);

  const std::vector<RecordedTensor>& tensors() const { return tensors_; }
  const std::map<std::uint64_t, RecordedCalibration>& calibrations() const { return calibrations_; }
  // Distinct sequences (valid tensors of at least the min version when one was given).
  std::size_t distinctSequences() const { return min_version_ == 0 ? seen_.size() : counted_.size(); }
  std::size_t duplicates() const { return duplicates_; }
  std::size_t gaps() const { return gaps_; }
  std::uint64_t missingInGaps() const { return missing_in_gaps_; }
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
  std::uint64_t min_version_;
  std::vector<RecordedTensor> tensors_;
  std::map<std::uint64_t, RecordedCalibration> calibrations_;
  std::unordered_set<std::uint64_t> seen_, counted_;
  std::size_t duplicates_ = 0, gaps_ = 0;
  std::uint64_t missing_in_gaps_ = 0;
  std::optional<std::uint64_t> next_;
};

}  // namespace magtensor
