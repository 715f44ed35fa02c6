#pragma once
// magtensor-compensation: raw samples + calibration -> tensors.
#include <memory>
#include <optional>

#include "compensation.hpp"
#include "magtensor/dds/config.hpp"

namespace magtensor {

struct CompensationConfig {
  dds::ComponentConfig common;
  dds::ArraySettings array;
  CalibrationLimits calibration_limits;  // what a received calibration is checked against
  FullScale full_scale;                  // readings/outputs beyond it are refused
  // <refusal_log quiet_samples=""/>: valid samples of an array in a row that end an episode of
  // its refused samples (dds::kRawSampleQuietRun says why 100).
  std::size_t refusal_quiet_samples = dds::kRawSampleQuietRun;
  std::string state_file;  // calibration in use kept here (<state file=""/>, --state-file); "" = off
  // <flow pace="real-time|fast" ack_wait_ms="2000" queue_histories="10"/>, --pace, --ack-wait-ms.
  // real-time (default): samples are compensated on the DDS thread, nothing ever waits for a
  // tensor reader. fast (replays as fast as acknowledged): samples go through a queue of
  // queue_histories raw-reader histories to a worker thread that waits for the tensor readers'
  // acknowledgments every half tensor history, at most ack_wait_ms (Publisher::paceToReaders).
  bool fast = false;
  int ack_wait_ms = 2000;
  int queue_histories = 10;
};

std::optional<CompensationConfig> compensationConfigFromCommandLine(int argc, char** argv);

class CompensationNode {
 public:
  explicit CompensationNode(CompensationConfig config);
  ~CompensationNode();
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace magtensor
