#pragma once
// Compensation logic, DDS-free: raw sample + newest calibration -> tensor (METHOD §2, §4, §6).
// The compensation itself is the core's compensatedTensor(); nothing is reimplemented here.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "magtensor/core/calibration.hpp"
#include "magtensor/dds/refusals.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

// Rotation invariants of a 3×3 tensor (idl/tensor.idl): trace, ‖(G−Gᵀ)/2‖_F, ‖G‖_F.
struct TensorInvariants {
  double trace = 0.0;
  double asymmetry_norm = 0.0;
  double contraction = 0.0;
};
TensorInvariants tensorInvariants(const Mat3& g);

struct TensorResult {
  std::uint32_t array_id = 0;
  std::uint64_t sequence = 0;
  std::int64_t source_timestamp_ns = 0;
  Mat3 raw_gradient = Mat3::Zero();  // G'
  TensorInvariants raw_invariants;
  bool compensated_valid = false;          // false until a calibration is in use
  Mat3 compensated = Mat3::Zero();         // Ĝ, zero when not valid
  TensorInvariants compensated_invariants;
  Vec3 calibrated_field = Vec3::Zero();    // sensor 1, body frame
  std::uint64_t calibration_version = 0;
  std::string calibration_method;
  // process(): the episode of refusals this sample ended (the quiet run's last valid sample).
  std::optional<dds::RefusalEpisodes::Episode> episode_ended;
};

struct Rejection {
  Rejection(std::string r, std::string m, std::optional<dds::OutOfScale> w = std::nullopt)
      : reason(std::move(r)), message(std::move(m)), what(std::move(w)) {}
  std::string reason;   // short code for the status counters
  std::string message;  // names the sample / calibration and the problem
  std::optional<dds::OutOfScale> what;  // the value beyond full scale, by its IDL field
  // process(): the first refused sample of its array since a valid one (dds::RefusalEpisodes:
  // the node logs this one as a warning, counts the others).
  bool episode_start = false;
};

// Full scales: a reading, G' or Ĝ entry beyond these (or non-finite) is refused, never published.
struct FullScale {
  double field_nT = 1.0e6;             // |B'| per axis of every sensor, and the calibrated field
  double gradient_nT_per_m = 1.0e7;    // every entry of G' and Ĝ
};

class Compensator {
 public:
  Compensator(std::uint32_t array_id, const Tetrahedron& geometry, FullScale full_scale = {},
              std::size_t refusal_quiet_samples = dds::kRawSampleQuietRun);

  // A calibration for `array_id` (already checked by checkCalibration()): used when it is for
  // our array and its version is above the one in use. Otherwise the rejection says why.
  std::optional<Rejection> offer(const Calibration& c, std::uint32_t array_id);
  const std::optional<Calibration>& current() const { return current_; }

  // Not const: a calibration with eddy terms (METHOD §10) keeps the derivative filter's state
  // across samples (restarted by a new calibration or a gap in the sequence numbers).
  // Each refusal is one of an episode of its array's samples (Rejection::episode_start);
  // refusal_quiet_samples consecutive valid samples of that array end it
  // (TensorResult::episode_ended). Valid samples inside an episode are compensated as any other.
  std::variant<TensorResult, Rejection> process(const RawSample& s);
  // Episodes not ended yet: array id -> counts so far.
  const std::map<std::uint64_t, dds::RefusalEpisodes::Episode>& openRefusals() const { return episodes_.open(); }

 private:
  std::variant<TensorResult, Rejection> compute(const RawSample& s);

  std::uint32_t array_id_;
  Tetrahedron geometry_;
  FullScale full_scale_;
  std::optional<Calibration> current_;
  EddyFilter eddy_filter_;
  dds::RefusalEpisodes episodes_;  // streams: array ids of the raw samples
};

}  // namespace magtensor
