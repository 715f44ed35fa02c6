#pragma once
// magtensor-acquisition: reads samples from the configured source and publishes raw array
// samples, navigation and (when simulating) truth.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "acquisition.hpp"
#include "magtensor/dds/config.hpp"

namespace magtensor {

struct AcquisitionConfig {
  dds::ComponentConfig common;
  std::string source = "scenario";   // scenario | csv | stream
  std::string scenario_file;         // source=scenario
  std::string csv_file;              // source=csv
  std::string stream = "stdin";      // source=stream: "stdin", "tcp://HOST:PORT" or a device/FIFO path
  bool real_time = true;             // pace by sample timestamps; false = as fast as possible
  bool tag_from_evaluation_plan = true;
  bool publish_truth = true;
  // Readers to wait for before the first sample, per topic role (raw_sample, navigation, truth):
  // a VOLATILE reader gets only what is written after its writer matched it.
  std::map<std::string, int> wait_for_readers;
  int reader_wait_ms = 10000;
  int ack_wait_ms = 2000;            // fast pace: longest wait for readers' acknowledgments
  bool exit_at_end = true;
  SampleLimits sample_limits;          // <limits field_full_scale_nT="" position_max_m=""/>
  std::int64_t max_timestamp_jump_ns = 10'000'000'000;  // <limits max_timestamp_jump_s=""/>
  // <refusal_log quiet_samples=""/>: valid samples in a row that end an episode of refusals
  // (dds::kRawSampleQuietRun says why 100).
  std::size_t refusal_quiet_samples = dds::kRawSampleQuietRun;
  int drain_ms = 5000;               // at the end, wait this long for acknowledgments
  std::string record_file;           // also write every published sample here (text format)
};

// "N" or "ROLE=N[,ROLE=N...]" (roles raw_sample, navigation, truth; a bare N counts raw-sample
// readers): what --wait-readers and <publish wait_for_readers=""> take. Throws naming the item.
std::map<std::string, int> parseReaderWait(const std::string& text);

// Reads --config and the overrides; nullopt when --help was printed.
std::optional<AcquisitionConfig> acquisitionConfigFromCommandLine(int argc, char** argv);

class AcquisitionNode {
 public:
  explicit AcquisitionNode(AcquisitionConfig config);
  ~AcquisitionNode();
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace magtensor
