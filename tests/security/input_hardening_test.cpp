// Hardened sample input (issue 10): line ends, NUL bytes, over-long lines, directories,
// sequence order, timestamp jumps, physical range of samples, output full scale.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <unistd.h>

#include <climits>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "acquisition.hpp"
#include "compensation.hpp"

namespace magtensor {
namespace {

RawSample sample(std::uint64_t seq) {
  RawSample s;
  s.array_id = 1;
  s.sequence = seq;
  s.timestamp_ns = 100000000LL * static_cast<std::int64_t>(seq);
  for (int i = 0; i < kSensorCount; ++i) s.raw[i] = Vec3(20000.5 + i, 1000.0 - i, 45000.0 + 2 * i);
  return s;
}

// A fresh directory per test (ctest -j, CI not isolated): removed at the end.
struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/magtensor-hardening-XXXXXX";
    path = ::mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string p = path + "/" + name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
};

struct Drained {
  std::vector<RawSample> samples;
  std::vector<SampleRejection> rejections;
};
Drained drain(LineSource& src) {
  Drained d;
  for (int guard = 0; guard < 1000; ++guard) {
    auto r = src.next(std::chrono::milliseconds(200));
    for (auto& rej : src.takeRejections()) d.rejections.push_back(rej);
    if (r.status == SampleSource::Status::End) break;
    if (r.status == SampleSource::Status::Sample) d.samples.push_back(r.sample.sample);
  }
  return d;
}

std::string lines(const std::string& end, int n) {
  std::string s = sampleCsvHeader() + end;
  for (int i = 0; i < n; ++i) s += formatSampleLine(sample(i)) + end;
  return s;
}

TEST(LineEnds, CrOnlyCrlfAndMixedFilesGiveEverySample) {
  TempDir t;
  for (const char* end : {"\n", "\r\n", "\r"}) {
    auto src = LineSource::openFile(t.write("f.csv", lines(end, 10)));
    const auto d = drain(*src);
    EXPECT_EQ(d.samples.size(), 10u) << "line end " << static_cast<int>(end[0]) << static_cast<int>(end[1]);
    EXPECT_TRUE(d.rejections.empty());
  }
  std::string mixed = sampleCsvHeader() + "\r";
  const char* ends[] = {"\n", "\r\n", "\r"};
  for (int i = 0; i < 9; ++i) mixed += formatSampleLine(sample(i)) + ends[i % 3];
  auto src = LineSource::openFile(t.write("mixed.csv", mixed));
  EXPECT_EQ(drain(*src).samples.size(), 9u);
}

TEST(LineContent, NulByteIsRefusedWithItsLineNumberAndNeighboursKept) {
  TempDir t;
  std::string bytes = sampleCsvHeader() + "\n" + formatSampleLine(sample(0)) + "\n";
  std::string bad = formatSampleLine(sample(1));
  bad.insert(bad.find(',', 30), std::string("\0garbage", 8));
  bytes += bad + "\n" + formatSampleLine(sample(2)) + "\n";
  auto src = LineSource::openFile(t.write("nul.csv", bytes));
  const auto d = drain(*src);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[1].sequence, 2u);
  ASSERT_EQ(d.rejections.size(), 1u);
  EXPECT_EQ(d.rejections[0].reason, "bad_line");
  EXPECT_NE(d.rejections[0].message.find("nul.csv:3:"), std::string::npos) << d.rejections[0].message;
}

TEST(LineContent, OverLongLinesAreRefusedAndTheBufferStaysBounded) {
  TempDir t;
  std::string bytes = formatSampleLine(sample(0)) + "\n" + std::string(100000, '7') + "\n" +
                      formatSampleLine(sample(1)) + "\n";
  auto src = LineSource::openFile(t.write("long.csv", bytes));
  const auto d = drain(*src);
  EXPECT_EQ(d.samples.size(), 2u);
  ASSERT_EQ(d.rejections.size(), 1u);
  EXPECT_EQ(d.rejections[0].reason, "line_too_long");
  EXPECT_NE(d.rejections[0].message.find(":2:"), std::string::npos) << d.rejections[0].message;
  // An endless line (/dev/zero) returns control instead of growing until killed.
  auto zero = LineSource::openFile("/dev/zero");
  auto r = zero->next(std::chrono::milliseconds(300));
  EXPECT_EQ(r.status, SampleSource::Status::Pending);
  const auto rej = zero->takeRejections();
  ASSERT_FALSE(rej.empty());
  EXPECT_EQ(rej[0].reason, "line_too_long");
}

TEST(Files, ADirectoryIsRefusedByName) {
  TempDir t;
  try {
    LineSource::openFile(t.path);
    FAIL() << "a directory was opened as a sample file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(Order, DuplicatesAndBackwardsRefusedGapsAndJumpsWarned) {
  StreamOrder o(10'000'000'000);
  EXPECT_FALSE(o.offer(5, 0).rejection);
  auto v = o.offer(5, 1);
  ASSERT_TRUE(v.rejection);
  EXPECT_EQ(v.rejection->reason, "sequence_duplicate");
  v = o.offer(4, 2);
  ASSERT_TRUE(v.rejection);
  EXPECT_EQ(v.rejection->reason, "sequence_backwards");
  v = o.offer(9, 3);
  EXPECT_FALSE(v.rejection);
  ASSERT_TRUE(v.warning);
  EXPECT_EQ(v.warning->reason, "sequence_gap");
  v = o.offer(10, 100'000'000'000'000'000);  // 1e17 ns later
  ASSERT_TRUE(v.warning);
  EXPECT_EQ(v.warning->reason, "timestamp_jump");
  StreamOrder extreme;
  extreme.offer(0, INT64_MIN);
  v = extreme.offer(1, INT64_MAX);  // signed overflow before (UBSan)
  ASSERT_TRUE(v.warning);
  EXPECT_EQ(v.warning->reason, "timestamp_jump");
}

TEST(Pacing, AJumpBeyondTheBoundIsNotWaitedFor) {
  Pacer p(true, 10'000'000'000);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(p.delayFor(0, t0).count(), 0);
  EXPECT_EQ(p.delayFor(500'000'000, t0).count(), 500'000'000);  // within the bound: paced
  EXPECT_FALSE(p.jumped());
  EXPECT_EQ(p.delayFor(100'000'000'000'000'000, t0).count(), 0);  // 3.2 years: re-anchored
  EXPECT_TRUE(p.jumped());
  EXPECT_EQ(p.delayFor(100'000'000'100'000'000, t0).count(), 100'000'000);  // paced again after it
  Pacer q(true);
  q.delayFor(INT64_MIN, t0);
  EXPECT_EQ(q.delayFor(INT64_MAX, t0).count(), 0);
  EXPECT_TRUE(q.jumped());
}

TEST(Range, AbsurdSamplesAreNeverPublished) {
  RawSample s = sample(3);
  EXPECT_FALSE(checkSampleRange(s, {}));
  s.raw[1].x() = 1e300;
  auto r = checkSampleRange(s, {});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, "sample_out_of_range");
  EXPECT_NE(r->message.find("sensor 2"), std::string::npos);
  ASSERT_TRUE(r->what);  // the node's once-per-episode warning names field, value and limits
  EXPECT_EQ(r->what->field, "raw[1].x");
  EXPECT_EQ(r->what->value, 1e300);
  EXPECT_EQ(r->what->min, -1e6);
  EXPECT_EQ(r->what->max, 1e6);
  s = sample(3);
  s.raw[0].z() = std::nan("");
  EXPECT_TRUE(checkSampleRange(s, {}));
  s = sample(3);
  s.pose.position.x() = -1e300;
  r = checkSampleRange(s, {});
  ASSERT_TRUE(r && r->what);
  EXPECT_EQ(r->what->field, "position.x");
  EXPECT_EQ(r->what->max, 1e7);
  // The line parser applies the same check.
  s = sample(3);
  s.raw[3].y() = 5e7;
  auto parsed = parseSampleLine(formatSampleLine(s), "x");
  ASSERT_TRUE(parsed && std::holds_alternative<SampleRejection>(*parsed));
  EXPECT_EQ(std::get<SampleRejection>(*parsed).reason, "sample_out_of_range");
}

TEST(Outputs, OverflowingTensorsAreRefusedNotPublished) {
  const SensorVectors unit = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  // Full scale wide enough to admit ±1.7e308 readings: G' overflows to inf, which the output
  // check catches (the compensator checked inputs only before).
  const double big = std::numeric_limits<double>::max();
  Compensator c(1, Tetrahedron(unit), FullScale{big, big});
  RawSample s = sample(1);
  s.raw[0] = Vec3(-1.7e308, 0, 0);
  s.raw[1] = Vec3(1.7e308, 0, 0);
  auto out = c.process(s);
  ASSERT_TRUE(std::holds_alternative<Rejection>(out));
  EXPECT_EQ(std::get<Rejection>(out).reason, "output_out_of_range");
  // Default full scale: the reading itself is refused.
  Compensator d(1, Tetrahedron(unit));
  out = d.process(s);
  ASSERT_TRUE(std::holds_alternative<Rejection>(out));
  EXPECT_EQ(std::get<Rejection>(out).reason, "sample_out_of_range");
  EXPECT_TRUE(std::holds_alternative<TensorResult>(d.process(sample(2))));
}

}  // namespace
}  // namespace magtensor
