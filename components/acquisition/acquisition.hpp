#pragma once
// Acquisition logic, DDS-free: sample sources (scenario simulator, CSV replay, line-oriented
// text stream) and the text format they share (FORMAT.md in this folder).
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "magtensor/dds/refusals.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

struct AcquiredSample {
  RawSample sample;                  // raw readings + navigation pose
  std::optional<SampleTruth> truth;  // only when simulating
};

// A line that could not be used: `reason` is a short code for the status counters,
// `message` names the source, line, column and problem.
struct SampleRejection {
  SampleRejection(std::string r, std::string m, std::optional<dds::OutOfScale> w = std::nullopt)
      : reason(std::move(r)), message(std::move(m)), what(std::move(w)) {}
  std::string reason;
  std::string message;
  std::optional<dds::OutOfScale> what;  // checkSampleRange(): the value beyond its limit (IDL field)
};

// ---- Text format (FORMAT.md) ----------------------------------------------------------
// 23 comma-separated fields: array_id,sequence,timestamp_ns,phase, b1_x..b4_z (12, nT),
// pos_x,pos_y,pos_z (m, NED), q_w,q_x,q_y,q_z (body->world).
constexpr std::size_t kMaxLineLength = 4096;  // a valid line is < 600 bytes; longer is refused
std::string sampleCsvHeader();
std::string formatSampleLine(const RawSample& s);
// nullopt for a line to skip silently (blank, '#' comment, the header).
using ParsedLine = std::variant<RawSample, SampleRejection>;
std::optional<ParsedLine> parseSampleLine(const std::string& line, const std::string& where);
Phase parsePhase(const std::string& text);  // throws std::invalid_argument naming the text

// Physical plausibility of a sample (any source): readings within the magnetometers' full
// scale, position within a bound, unit attitude. Nothing beyond is ever published.
struct SampleLimits {
  double field_full_scale_nT = 1.0e6;  // per axis
  double position_max_m = 1.0e7;       // per axis (beyond the Earth's radius)
};
std::optional<SampleRejection> checkSampleRange(const RawSample& s, const SampleLimits& limits);

// Order of a replayed or streamed sequence: duplicates and backwards sequence numbers are
// refused; gaps and timestamp jumps beyond a bound (or backwards) are warnings (counted).
class StreamOrder {
 public:
  explicit StreamOrder(std::int64_t max_jump_ns = 10'000'000'000) : max_jump_ns_(max_jump_ns) {}
  struct Verdict {
    std::optional<SampleRejection> rejection;  // do not publish
    std::optional<SampleRejection> warning;    // publish, but count and log
  };
  Verdict offer(std::uint64_t sequence, std::int64_t timestamp_ns);

 private:
  std::int64_t max_jump_ns_;
  bool started_ = false;
  std::uint64_t last_sequence_ = 0;
  std::int64_t last_timestamp_ = 0;
};

// ---- Sources ---------------------------------------------------------------------------
class SampleSource {
 public:
  enum class Status { Sample, Pending, End };
  struct Result {
    Status status = Status::End;
    AcquiredSample sample;
  };
  virtual ~SampleSource() = default;
  // Next sample; waits at most `timeout` for a stream source (Pending when nothing came).
  virtual Result next(std::chrono::milliseconds timeout) = 0;
  virtual std::string describe() const = 0;
  // Rejected lines since the last call (stream sources).
  std::vector<SampleRejection> takeRejections();

 protected:
  std::vector<SampleRejection> rejections_;
};

struct ScenarioSourceOptions {
  // Tag samples from the scenario's evaluation plan: the manoeuvre segment as
  // calibration_manoeuvre and the target window as target_window (otherwise the segment phase).
  bool tag_from_evaluation_plan = true;
  std::int64_t start_timestamp_ns = 0;  // timestamp of the first sample; then +1/rate each
  std::uint64_t first_sequence = 0;
};

// The scenario simulator of the core: every sample with its truth.
class ScenarioSource : public SampleSource {
 public:
  ScenarioSource(const Scenario& scenario, const ScenarioSourceOptions& options = {});
  Result next(std::chrono::milliseconds timeout) override;
  std::string describe() const override;
  std::size_t size() const { return samples_.size(); }

 private:
  std::string name_;
  std::vector<AcquiredSample> samples_;
  std::size_t next_ = 0;
};

// Lines from a file descriptor (file, pipe, stdin, serial device, TCP socket), in the text
// format. Bad lines are rejected (counted, reported) and the good lines around them kept.
class LineSource : public SampleSource {
 public:
  // Takes ownership of fd (closes it) unless it is 0 (stdin).
  LineSource(int fd, std::string name);
  ~LineSource() override;
  Result next(std::chrono::milliseconds timeout) override;
  std::string describe() const override { return name_; }

  static std::unique_ptr<LineSource> openFile(const std::string& path);       // CSV replay, device, FIFO
  static std::unique_ptr<LineSource> openStdin();
  static std::unique_ptr<LineSource> connectTcp(const std::string& host, int port);

 private:
  bool readMore(std::chrono::milliseconds timeout);  // false on EOF
  int fd_;
  std::string name_;
  std::string buffer_;
  std::size_t line_no_ = 0;
  std::size_t scanned_ = 0;  // bytes of buffer_ already searched for a line end
  bool skipping_ = false;    // inside an over-long line
  bool eof_ = false;
};

// Real-time pacing by sample timestamps: sample i is released at t0 + (ts_i − ts_0).
class Pacer {
 public:
  explicit Pacer(bool real_time, std::int64_t max_jump_ns = 10'000'000'000)
      : real_time_(real_time), max_jump_ns_(max_jump_ns) {}
  // The absolute time a sample with this timestamp is due: the first sample's release time
  // plus the timestamp difference, to the nanosecond, so the schedule never drifts nor
  // rounds. A sample found more than one sample period late (the process was stopped or
  // starved) re-anchors the schedule at `now` instead of releasing the backlog in a burst.
  // A timestamp step beyond max_jump_ns (or backwards) re-anchors too, without waiting (a
  // 1e17 ns jump would otherwise wait 3 years); differences are taken in long double.
  std::chrono::steady_clock::time_point dueAt(std::int64_t timestamp_ns,
                                              std::chrono::steady_clock::time_point now);
  // How long to wait before releasing a sample with this timestamp (dueAt - now, >= 0).
  std::chrono::nanoseconds delayFor(std::int64_t timestamp_ns,
                                    std::chrono::steady_clock::time_point now);
  std::uint64_t slips() const { return slips_; }
  // The last dueAt()/delayFor() met a step beyond max_jump_ns (or backwards): it did not wait.
  bool jumped() const { return jumped_; }

 private:
  bool real_time_;
  std::int64_t max_jump_ns_;
  bool jumped_ = false;
  bool started_ = false;
  std::int64_t ts0_ = 0, last_ts_ = 0;
  std::chrono::steady_clock::time_point t0_{};
  std::uint64_t slips_ = 0;
};

}  // namespace magtensor
