// Acquisition logic without DDS: text format, sources, pacing.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <sstream>
#include <thread>

#include "acquisition.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

const std::string kPaper = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/paper.xml";

RawSample sample(std::uint64_t seq) {
  RawSample s;
  s.array_id = 7;
  s.sequence = seq;
  s.timestamp_ns = 1000000000LL * static_cast<std::int64_t>(seq) + 123;
  s.phase = Phase::TargetWindow;
  for (int i = 0; i < kSensorCount; ++i) s.raw[i] = Vec3(20000.123456789 + i, -1000.0 / 3.0 * i, 45000.0 + M_PI * i);
  s.pose.position = Vec3(-100.0 + seq, 30.0, 20.0);
  s.pose.attitude = attitudeFromEuler(0.3, -0.2, 0.1);
  return s;
}

TEST(SampleText, RoundTripIsExact) {
  const RawSample s = sample(42);
  auto parsed = parseSampleLine(formatSampleLine(s), "test");
  ASSERT_TRUE(parsed);
  ASSERT_TRUE(std::holds_alternative<RawSample>(*parsed)) << std::get<SampleRejection>(*parsed).message;
  const auto& r = std::get<RawSample>(*parsed);
  EXPECT_EQ(r.array_id, 7u);
  EXPECT_EQ(r.sequence, 42u);
  EXPECT_EQ(r.timestamp_ns, s.timestamp_ns);
  EXPECT_EQ(r.phase, Phase::TargetWindow);
  for (int i = 0; i < kSensorCount; ++i) EXPECT_EQ(r.raw[i], s.raw[i]);
  EXPECT_EQ(r.pose.position, s.pose.position);
  EXPECT_EQ(r.pose.attitude.coeffs(), s.pose.attitude.coeffs());
}

TEST(SampleText, SkipsHeaderCommentsAndBlankLines) {
  EXPECT_FALSE(parseSampleLine(sampleCsvHeader(), "x"));
  EXPECT_FALSE(parseSampleLine("# recorded 2026", "x"));
  EXPECT_FALSE(parseSampleLine("   ", "x"));
}

std::string withField(const std::string& line, std::size_t index, const std::string& value) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) f.push_back(item);
  f.at(index) = value;
  std::string out;
  for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
  return out;
}

std::string rejection(const std::string& line) {
  auto p = parseSampleLine(line, "file.csv:9");
  if (!p || !std::holds_alternative<SampleRejection>(*p)) return "";
  return std::get<SampleRejection>(*p).message;
}

TEST(SampleText, BadLinesAreRefusedNamingLineAndColumn) {
  std::string good = formatSampleLine(sample(1));
  EXPECT_NE(rejection("1,2,3").find("file.csv:9: expected 23 fields, found 3"), std::string::npos);
  const std::string nan = withField(good, 4, "nan");
  EXPECT_NE(rejection(nan).find("column 5 (b1_x): 'nan' is not a finite number"), std::string::npos) << rejection(nan);
  const std::string phase = withField(good, 3, "cruise");
  EXPECT_NE(rejection(phase).find("column 4 (phase): phase 'cruise'"), std::string::npos) << rejection(phase);
  const std::string text = withField(good, 0, "x");
  EXPECT_NE(rejection(text).find("column 1 (array_id)"), std::string::npos);
  RawSample s = sample(2);
  s.pose.attitude.coeffs() *= 2.0;
  EXPECT_NE(rejection(formatSampleLine(s)).find("quaternion norm"), std::string::npos);
}

std::vector<RawSample> drain(SampleSource& src, std::vector<SampleRejection>& rejections) {
  std::vector<RawSample> out;
  for (int guard = 0; guard < 10000; ++guard) {
    auto r = src.next(std::chrono::milliseconds(2000));
    for (auto& j : src.takeRejections()) rejections.push_back(j);
    if (r.status == SampleSource::Status::End) break;
    if (r.status == SampleSource::Status::Sample) out.push_back(r.sample.sample);
  }
  return out;
}

TEST(LineSourceTest, KeepsTheGoodLinesAroundABadOne) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const std::string text = sampleCsvHeader() + "\n" + formatSampleLine(sample(0)) + "\n1,2,3\n" +
                           formatSampleLine(sample(2));  // last line without newline
  ASSERT_EQ(write(fds[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fds[1]);
  LineSource src(fds[0], "pipe");
  std::vector<SampleRejection> rej;
  auto got = drain(src, rej);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].sequence, 0u);
  EXPECT_EQ(got[1].sequence, 2u);
  ASSERT_EQ(rej.size(), 1u);
  EXPECT_EQ(rej[0].reason, "wrong_field_count");
  EXPECT_NE(rej[0].message.find("pipe:3:"), std::string::npos) << rej[0].message;
}

TEST(LineSourceTest, ReadsATcpStreamOnLoopback) {
  const int server = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  ASSERT_EQ(bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(listen(server, 1), 0);
  socklen_t len = sizeof addr;
  getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  std::thread feeder([server] {
    const int c = accept(server, nullptr, nullptr);
    for (int i = 0; i < 5; ++i) {
      const std::string l = formatSampleLine(sample(i)) + "\n";
      (void)!write(c, l.data(), l.size());
    }
    close(c);
  });
  auto src = LineSource::connectTcp("127.0.0.1", port);
  std::vector<SampleRejection> rej;
  auto got = drain(*src, rej);
  feeder.join();
  close(server);
  ASSERT_EQ(got.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(got[i].sequence, static_cast<std::uint64_t>(i));
  EXPECT_TRUE(rej.empty());
}

TEST(LineSourceTest, MissingFileAndRefusedConnectionAreNamed) {
  try {
    LineSource::openFile("/nonexistent/replay.csv");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/replay.csv"), std::string::npos);
  }
  try {
    LineSource::connectTcp("127.0.0.1", 1);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("tcp://127.0.0.1:1"), std::string::npos);
  }
}

TEST(ScenarioSourceTest, PublishesEverySimulatedSampleTaggedByTheEvaluationPlan) {
  const Scenario sc = loadScenarioFile(kPaper);
  const auto sim = Simulator(sc).run();
  ScenarioSource src(sc);
  ASSERT_EQ(src.size(), sc.totalSamples());
  const auto& plan = sc.evaluation;
  ASSERT_TRUE(plan.manoeuvre_segment && plan.target_window);
  const std::size_t m0 = sc.globalIndex(*plan.manoeuvre_segment, 0);
  const std::size_t m1 = m0 + sc.segment(*plan.manoeuvre_segment).samples;
  const std::size_t w0 = sc.globalIndex(plan.target_window->segment, plan.target_window->first);
  const std::size_t w1 = w0 + plan.target_window->count;
  std::size_t i = 0, manoeuvre = 0, window = 0;
  for (;; ++i) {
    auto r = src.next(std::chrono::milliseconds(0));
    if (r.status == SampleSource::Status::End) break;
    const auto& s = r.sample.sample;
    EXPECT_EQ(s.sequence, i);
    EXPECT_EQ(s.timestamp_ns, std::llround(i * 1e9 / sc.sample_rate_hz));
    EXPECT_EQ(s.array_id, sc.array_id);
    for (int k = 0; k < kSensorCount; ++k) EXPECT_EQ(s.raw[k], sim[i].sample.raw[k]);
    ASSERT_TRUE(r.sample.truth);
    EXPECT_EQ(r.sample.truth->gradient_ideal, sim[i].truth.gradient_ideal);
    const Phase want = (i >= m0 && i < m1) ? Phase::CalibrationManoeuvre
                       : (i >= w0 && i < w1) ? Phase::TargetWindow : sim[i].sample.phase;
    EXPECT_EQ(s.phase, want) << i;
    manoeuvre += s.phase == Phase::CalibrationManoeuvre;
    window += s.phase == Phase::TargetWindow;
  }
  EXPECT_EQ(i, sc.totalSamples());
  EXPECT_EQ(manoeuvre, m1 - m0);
  EXPECT_EQ(window, plan.target_window->count);
}

TEST(PacerTest, RealTimeFollowsTimestampsFastDoesNotWait) {
  const auto t0 = std::chrono::steady_clock::now();
  Pacer rt(true);
  EXPECT_EQ(rt.delayFor(5'000'000'000LL, t0).count(), 0);
  EXPECT_EQ(rt.delayFor(5'100'000'000LL, t0).count(), 100'000'000);
  EXPECT_EQ(rt.delayFor(5'100'000'000LL, t0 + std::chrono::milliseconds(40)).count(), 60'000'000);
  EXPECT_EQ(rt.delayFor(5'100'000'000LL, t0 + std::chrono::milliseconds(150)).count(), 0);
  Pacer fast(false);
  EXPECT_EQ(fast.delayFor(0, t0).count(), 0);
  EXPECT_EQ(fast.delayFor(9'000'000'000LL, t0).count(), 0);
}

}  // namespace
}  // namespace magtensor
