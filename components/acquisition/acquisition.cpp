#include "acquisition.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace magtensor {

namespace {
const char* kColumns[] = {"array_id", "sequence", "timestamp_ns", "phase",
                          "b1_x", "b1_y", "b1_z", "b2_x", "b2_y", "b2_z",
                          "b3_x", "b3_y", "b3_z", "b4_x", "b4_y", "b4_z",
                          "pos_x", "pos_y", "pos_z", "q_w", "q_x", "q_y", "q_z"};
constexpr std::size_t kColumnCount = sizeof(kColumns) / sizeof(kColumns[0]);

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool parseUnsigned(const std::string& t, std::uint64_t& out) {
  if (t.empty() || t[0] == '-' || t[0] == '+') return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoull(t.c_str(), &end, 10);
  return errno == 0 && *end == '\0';
}
bool parseSigned(const std::string& t, std::int64_t& out) {
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoll(t.c_str(), &end, 10);
  return errno == 0 && *end == '\0';
}
bool parseDouble(const std::string& t, double& out) {
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return *end == '\0' && std::isfinite(out);
}
}  // namespace

std::string sampleCsvHeader() {
  std::string h;
  for (std::size_t i = 0; i < kColumnCount; ++i) h += (i ? "," : "") + std::string(kColumns[i]);
  return h;
}

std::string formatSampleLine(const RawSample& s) {
  std::ostringstream o;
  o.precision(17);
  o << s.array_id << ',' << s.sequence << ',' << s.timestamp_ns << ',' << toString(s.phase);
  for (const auto& b : s.raw) o << ',' << b.x() << ',' << b.y() << ',' << b.z();
  const auto& p = s.pose.position;
  const auto& q = s.pose.attitude;
  o << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << q.w() << ',' << q.x() << ',' << q.y()
    << ',' << q.z();
  return o.str();
}

Phase parsePhase(const std::string& text) {
  if (text == "unspecified") return Phase::Unspecified;
  if (text == "calibration_manoeuvre") return Phase::CalibrationManoeuvre;
  if (text == "target_window") return Phase::TargetWindow;
  if (text == "survey") return Phase::Survey;
  throw std::invalid_argument("phase '" + text +
                              "' is not one of unspecified, calibration_manoeuvre, target_window, survey");
}

std::optional<ParsedLine> parseSampleLine(const std::string& raw_line, const std::string& where) {
  // A NUL would cut a field short in strtod/strtoull (16682.08\0garbage read as 16682.08).
  if (raw_line.find('\0') != std::string::npos)
    return ParsedLine(SampleRejection{"bad_line", where + ": line holds a NUL byte at column " +
                                                      std::to_string(raw_line.find('\0') + 1)});
  if (raw_line.size() > kMaxLineLength)
    return ParsedLine(SampleRejection{"line_too_long", where + ": line of " + std::to_string(raw_line.size()) +
                                                           " bytes exceeds " + std::to_string(kMaxLineLength)});
  const std::string line = trim(raw_line);
  if (line.empty() || line[0] == '#' || line.rfind("array_id", 0) == 0) return std::nullopt;
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) f.push_back(trim(item));
  if (!line.empty() && line.back() == ',') f.push_back("");
  auto reject = [&](const std::string& reason, const std::string& msg) -> ParsedLine {
    return SampleRejection{reason, where + ": " + msg};
  };
  if (f.size() != kColumnCount)
    return reject("wrong_field_count", "expected " + std::to_string(kColumnCount) + " fields, found " +
                                           std::to_string(f.size()));
  RawSample s;
  std::uint64_t u = 0;
  std::int64_t i64 = 0;
  if (!parseUnsigned(f[0], u) || u > 0xffffffffULL)
    return reject("bad_field", "column 1 (array_id): '" + f[0] + "' is not an unsigned 32-bit integer");
  s.array_id = static_cast<std::uint32_t>(u);
  if (!parseUnsigned(f[1], u)) return reject("bad_field", "column 2 (sequence): '" + f[1] + "' is not an unsigned integer");
  s.sequence = u;
  if (!parseSigned(f[2], i64)) return reject("bad_field", "column 3 (timestamp_ns): '" + f[2] + "' is not an integer");
  s.timestamp_ns = i64;
  try {
    s.phase = parsePhase(f[3]);
  } catch (const std::invalid_argument& e) {
    return reject("bad_field", std::string("column 4 (phase): ") + e.what());
  }
  double v[19];
  for (int c = 0; c < 19; ++c)
    if (!parseDouble(f[4 + c], v[c]))
      return reject("bad_field", "column " + std::to_string(5 + c) + " (" + kColumns[4 + c] + "): '" + f[4 + c] +
                                     "' is not a finite number");
  for (int i = 0; i < kSensorCount; ++i) s.raw[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  s.pose.position = Vec3(v[12], v[13], v[14]);
  Quat q(v[15], v[16], v[17], v[18]);
  if (std::abs(q.norm() - 1.0) > 1e-6)
    return reject("bad_field", "columns 20-23 (q_w..q_z): quaternion norm " + std::to_string(q.norm()) + " is not 1");
  s.pose.attitude = q;
  if (auto rej = checkSampleRange(s, SampleLimits{})) return reject(rej->reason, rej->message);
  return ParsedLine(s);
}

std::optional<SampleRejection> checkSampleRange(const RawSample& s, const SampleLimits& limits) {
  // Built only for a refusal: this runs for every sample.
  auto refuse = [&](const std::string& problem, std::optional<dds::OutOfScale> what = std::nullopt) {
    return SampleRejection{"sample_out_of_range", "sample " + std::to_string(s.sequence) + ": " + problem, std::move(what)};
  };
  static const char* const kAxis[] = {".x", ".y", ".z"};
  const double fs = limits.field_full_scale_nT;
  for (int i = 0; i < kSensorCount; ++i)
    for (int a = 0; a < 3; ++a)
      if (!(std::abs(s.raw[i][a]) <= fs)) {  // IDL raw[0] is sensor 1
        dds::OutOfScale w{"raw[" + std::to_string(i) + "]" + kAxis[a], s.raw[i][a], -fs, fs};
        return refuse("sensor " + std::to_string(i + 1) + " axis " + std::to_string(a + 1) + ": " + w.describe() +
                          " nT (field full scale)", w);
      }
  const double pm = limits.position_max_m;
  for (int a = 0; a < 3; ++a)
    if (!(std::abs(s.pose.position[a]) <= pm)) {
      dds::OutOfScale w{std::string("position") + kAxis[a], s.pose.position[a], -pm, pm};
      return refuse("position axis " + std::to_string(a + 1) + ": " + w.describe() + " m", w);
    }
  const auto& q = s.pose.attitude;
  if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6)
    return refuse("attitude quaternion is not a unit quaternion (value: its norm)",
                  dds::OutOfScale{"attitude", q.norm(), 1.0 - 1e-6, 1.0 + 1e-6});
  return std::nullopt;
}

StreamOrder::Verdict StreamOrder::offer(std::uint64_t sequence, std::int64_t timestamp_ns) {
  Verdict v;
  if (!started_) {
    started_ = true;
  } else if (sequence == last_sequence_) {
    v.rejection = SampleRejection{"sequence_duplicate", "sequence " + std::to_string(sequence) + " repeated"};
  } else if (sequence < last_sequence_) {
    v.rejection = SampleRejection{"sequence_backwards", "sequence " + std::to_string(sequence) + " after " +
                                                            std::to_string(last_sequence_)};
  } else {
    if (sequence != last_sequence_ + 1)
      v.warning = SampleRejection{"sequence_gap", std::to_string(sequence - last_sequence_ - 1) +
                                                      " sequence number(s) missing before " + std::to_string(sequence)};
    // Differences in long double: INT64_MIN -> INT64_MAX must not overflow.
    const long double dt = static_cast<long double>(timestamp_ns) - static_cast<long double>(last_timestamp_);
    if (dt < 0 || dt > static_cast<long double>(max_jump_ns_))
      v.warning = SampleRejection{"timestamp_jump", "timestamp of sequence " + std::to_string(sequence) + " moves " +
                                                        std::to_string(static_cast<double>(dt) * 1e-9) +
                                                        " s (bound " + std::to_string(max_jump_ns_ * 1e-9) + " s)"};
  }
  if (!v.rejection) {
    last_sequence_ = sequence;
    last_timestamp_ = timestamp_ns;
  }
  return v;
}

std::vector<SampleRejection> SampleSource::takeRejections() {
  std::vector<SampleRejection> r;
  r.swap(rejections_);
  return r;
}

ScenarioSource::ScenarioSource(const Scenario& scenario, const ScenarioSourceOptions& options)
    : name_("scenario '" + scenario.name + "' (" + scenario.source + ")") {
  if (!(scenario.sample_rate_hz > 0)) throw std::invalid_argument(scenario.source + ": sample rate must be positive");
  const Simulator sim(scenario);
  auto all = sim.run();
  std::vector<Phase> phases(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) phases[i] = all[i].sample.phase;
  if (options.tag_from_evaluation_plan) {
    const auto& plan = scenario.evaluation;
    if (plan.manoeuvre_segment) {
      const auto& seg = scenario.segment(*plan.manoeuvre_segment);
      const std::size_t first = scenario.globalIndex(seg.name, 0);
      for (std::size_t i = 0; i < seg.samples; ++i) phases[first + i] = Phase::CalibrationManoeuvre;
    }
    if (plan.target_window) {
      const auto& w = *plan.target_window;
      const std::size_t first = scenario.globalIndex(w.segment, w.first);
      for (std::size_t i = 0; i < w.count; ++i) phases[first + i] = Phase::TargetWindow;
    }
  }
  const double period_ns = 1e9 / scenario.sample_rate_hz;
  samples_.reserve(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    AcquiredSample a{all[i].sample, all[i].truth};
    a.sample.array_id = scenario.array_id;
    a.sample.sequence = options.first_sequence + i;
    a.sample.timestamp_ns = options.start_timestamp_ns + static_cast<std::int64_t>(std::llround(i * period_ns));
    a.sample.phase = phases[i];
    samples_.push_back(std::move(a));
  }
}

SampleSource::Result ScenarioSource::next(std::chrono::milliseconds) {
  if (next_ >= samples_.size()) return {Status::End, {}};
  return {Status::Sample, samples_[next_++]};
}

std::string ScenarioSource::describe() const { return name_; }

LineSource::LineSource(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
LineSource::~LineSource() {
  if (fd_ > 0) ::close(fd_);
}

std::unique_ptr<LineSource> LineSource::openFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY);
  if (fd < 0) throw std::runtime_error("cannot open '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw std::runtime_error("'" + path + "' is a directory, not a sample file");
  }
  return std::make_unique<LineSource>(fd, path);
}

std::unique_ptr<LineSource> LineSource::openStdin() { return std::make_unique<LineSource>(0, "stdin"); }

std::unique_ptr<LineSource> LineSource::connectTcp(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const std::string where = "tcp://" + host + ":" + std::to_string(port);
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res) != 0 || !res)
    throw std::runtime_error(where + ": cannot resolve host");
  int fd = -1;
  for (addrinfo* a = res; a; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) break;
    ::close(fd);
    fd = -1;
  }
  freeaddrinfo(res);
  if (fd < 0) throw std::runtime_error(where + ": cannot connect: " + std::strerror(errno));
  return std::make_unique<LineSource>(fd, where);
}

bool LineSource::readMore(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r <= 0) return true;  // timeout (or EINTR): nothing yet
  char buf[8192];
  const ssize_t n = ::read(fd_, buf, sizeof buf);
  if (n <= 0) {
    eof_ = true;
    return false;
  }
  buffer_.append(buf, static_cast<std::size_t>(n));
  return true;
}

SampleSource::Result LineSource::next(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    // Lines end at LF, CRLF or a lone CR (old Mac files, mixed endings). Only the bytes not yet
    // scanned are searched, so a line arriving in pieces is not rescanned on every read.
    auto nl = buffer_.find_first_of("\r\n", scanned_);
    const bool cr_at_end = nl != std::string::npos && buffer_[nl] == '\r' && nl + 1 == buffer_.size() && !eof_;
    if (cr_at_end) {
      scanned_ = nl;  // a CR at the end of what we have: wait to see whether LF follows
      nl = std::string::npos;
    } else if (nl == std::string::npos) {
      scanned_ = buffer_.size();
    }
    if (nl == std::string::npos && eof_ && !buffer_.empty()) nl = buffer_.size();  // last line without an end
    if (nl == std::string::npos && !cr_at_end && buffer_.size() > kMaxLineLength) {
      // Bounded buffer: an endless line (/dev/zero) is refused once, then skipped to its end.
      if (!skipping_) {
        ++line_no_;
        rejections_.push_back({"line_too_long", name_ + ":" + std::to_string(line_no_) + ": no line end within " +
                                                    std::to_string(kMaxLineLength) + " bytes; skipped to the next"});
      }
      buffer_.clear();
      scanned_ = 0;
      skipping_ = true;
    }
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      std::size_t end = nl;
      if (end < buffer_.size() && buffer_[end] == '\r' && end + 1 < buffer_.size() && buffer_[end + 1] == '\n') ++end;
      buffer_.erase(0, std::min(end + 1, buffer_.size()));
      scanned_ = 0;
      if (skipping_) {  // the tail of an over-long line
        skipping_ = false;
        continue;
      }
      ++line_no_;
      auto parsed = parseSampleLine(line, name_ + ":" + std::to_string(line_no_));
      if (!parsed) continue;
      if (auto* rej = std::get_if<SampleRejection>(&*parsed)) {
        rejections_.push_back(*rej);
        continue;
      }
      return {Status::Sample, AcquiredSample{std::get<RawSample>(*parsed), std::nullopt}};
    }
    if (eof_) return {Status::End, {}};
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return {Status::Pending, {}};
    readMore(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now) + std::chrono::milliseconds(1));
  }
}

std::chrono::steady_clock::time_point Pacer::dueAt(std::int64_t ts, std::chrono::steady_clock::time_point now) {
  if (!real_time_) return now;
  if (!started_) {
    started_ = true;
    ts0_ = last_ts_ = ts;
    t0_ = now;
    jumped_ = false;
    return now;
  }
  const long double step = static_cast<long double>(ts) - static_cast<long double>(last_ts_);
  last_ts_ = ts;
  jumped_ = step < 0 || step > static_cast<long double>(max_jump_ns_);
  if (jumped_) {
    ts0_ = ts;
    t0_ = now;
    return now;
  }
  auto due = t0_ + std::chrono::nanoseconds(static_cast<std::int64_t>(
                       static_cast<long double>(ts) - static_cast<long double>(ts0_)));
  if (step > 0 && now - due > std::chrono::nanoseconds(static_cast<std::int64_t>(step))) {
    t0_ += now - due;  // more than a period late: shift the schedule, no catch-up burst
    due = now;
    ++slips_;
  }
  return due;
}

std::chrono::nanoseconds Pacer::delayFor(std::int64_t ts, std::chrono::steady_clock::time_point now) {
  const auto due = dueAt(ts, now);
  return due > now ? std::chrono::duration_cast<std::chrono::nanoseconds>(due - now) : std::chrono::nanoseconds(0);
}

}  // namespace magtensor
