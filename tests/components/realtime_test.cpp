// The real-time data path without DDS traffic (issue 8): bounded hand-off queues, episodes of
// QoS events, exact pacing without bursts, the identifier's bounded attitude memory, and the
// recorder's O(1) completeness counters.
#include <gtest/gtest.h>

#include <thread>
#include <variant>

#include "acquisition.hpp"
#include "identification.hpp"
#include "magtensor/dds/events.hpp"
#include "magtensor/dds/queue.hpp"
#include "recorder.hpp"

namespace magtensor {
namespace {

using namespace std::chrono_literals;

TEST(BoundedQueueTest, DropsTheOldestDroppableItemAndCountsIt) {
  dds::EventCounters ev;
  using Item = std::variant<int, std::string>;  // int = a sample, string = a calibration
  dds::BoundedQueue<Item> q("test_queue", 3, ev, [](const Item& i) { return std::holds_alternative<int>(i); });
  q.push(Item(std::string("calibration")));
  for (int i = 0; i < 5; ++i) q.push(Item(i));
  EXPECT_EQ(q.size(), 3u);
  // The calibration survives; of the samples only the newest two are left.
  EXPECT_EQ(std::get<std::string>(*q.popFor(0ms)), "calibration");
  EXPECT_EQ(std::get<int>(*q.popFor(0ms)), 3);
  EXPECT_EQ(std::get<int>(*q.popFor(0ms)), 4);
  EXPECT_FALSE(q.popFor(0ms).has_value());
  const auto s = ev.snapshot();
  EXPECT_EQ(s.total(dds::QosEvent::QueueDropped), 3u);
  EXPECT_EQ((s.by_topic.at({"test_queue", dds::QosEvent::QueueDropped})), 3u);
}

TEST(BoundedQueueTest, MemoryIsBoundedOnAnUnboundedStream) {
  dds::EventCounters ev;
  dds::BoundedQueue<int> q("q", 100, ev);
  for (int i = 0; i < 100000; ++i) q.push(i);
  EXPECT_EQ(q.size(), 100u);
  EXPECT_EQ(ev.snapshot().total(dds::QosEvent::QueueDropped), 99900u);
  EXPECT_EQ(*q.popFor(0ms), 99900);
}

TEST(EpisodeTest, CountsEveryEventOpensOnceAndEndsWhenTheConditionClears) {
  dds::EventCounters ev;
  dds::Episode e(dds::QosEvent::RequestedDeadlineMissed, "magtensor/tensor");
  EXPECT_FALSE(e.open());
  e.event(ev, 1, {{"writers", "w"}});
  EXPECT_TRUE(e.open());
  e.event(ev, 2, {});
  EXPECT_TRUE(e.open());
  e.end();
  EXPECT_FALSE(e.open());
  EXPECT_EQ(ev.snapshot().total(dds::QosEvent::RequestedDeadlineMissed), 3u);
}

TEST(EpisodeTest, AQuietEpisodeEndsByItself) {
  dds::EventCounters ev;
  dds::Episode e(dds::QosEvent::SampleLost, "t", 10ms);
  e.event(ev, 5, {});
  std::this_thread::sleep_for(20ms);
  e.event(ev, 1, {});  // a new episode (logged again), still counted
  EXPECT_TRUE(e.open());
  EXPECT_EQ(ev.snapshot().total(dds::QosEvent::SampleLost), 6u);
}

TEST(QosPolicyNameTest, NamesTheDdsPolicies) {
  EXPECT_EQ(dds::qosPolicyName(4), "DEADLINE");
  EXPECT_EQ(dds::qosPolicyName(11), "RELIABILITY");
  EXPECT_EQ(dds::qosPolicyName(8), "LIVELINESS");
  EXPECT_EQ(dds::qosPolicyName(2), "DURABILITY");
  EXPECT_EQ(dds::qosPolicyName(77), "POLICY_77");
}

TEST(PacerTest, DueTimesAreExactToTheNanosecondWithoutDrift) {
  const auto t0 = std::chrono::steady_clock::now();
  Pacer p(true);
  EXPECT_EQ(p.dueAt(0, t0), t0);
  // 5 kHz: 200 µs periods; every due time is t0 + k·200 µs exactly, however late we ask
  // (within one period).
  for (std::int64_t k = 1; k <= 5000; ++k) {
    const auto now = t0 + std::chrono::nanoseconds(k * 200000 + (k % 3) * 50000);
    EXPECT_EQ(p.dueAt(k * 200000, now), t0 + std::chrono::nanoseconds(k * 200000)) << k;
  }
  EXPECT_EQ(p.slips(), 0u);
}

TEST(PacerTest, MoreThanAPeriodLateReanchorsInsteadOfBursting) {
  const auto t0 = std::chrono::steady_clock::now();
  Pacer p(true);
  p.dueAt(0, t0);
  p.dueAt(1000000, t0 + 1ms);  // 1 kHz, on time
  // Stopped for 0.5 s: the next sample is released now, and the ones after it one period apart
  // (not 500 at once).
  const auto late = t0 + 501ms;
  EXPECT_EQ(p.dueAt(2000000, late), late);
  EXPECT_EQ(p.slips(), 1u);
  EXPECT_EQ(p.dueAt(3000000, late), late + 1ms);
  EXPECT_EQ(p.dueAt(4000000, late), late + 2ms);
}

IdentifierSettings settings() {
  IdentifierSettings s;
  s.method = "uniform-field";
  s.array_id = 1;
  s.use_manoeuvre = true;
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  return s;
}

TEST(IdentifierMemoryTest, AttitudesAreBoundedOnAnUnboundedSurvey) {
  Identifier id(settings());
  const std::uint64_t n = 5 * Identifier::kRecentAttitudes;
  for (std::uint64_t i = 0; i < n; ++i) {
    RawSample s;
    s.array_id = 1;
    s.sequence = i;
    s.phase = i >= 100 && i < 300 ? Phase::CalibrationManoeuvre : Phase::Survey;
    id.onSample(s);
    id.onNavigation(i, Quat::Identity());
  }
  // The 200 manoeuvre attitudes and the recent window, not the whole survey.
  EXPECT_LE(id.attitudesKept(), Identifier::kRecentAttitudes + 200 + 1);
  EXPECT_EQ(id.manoeuvreSamples(), 200u);
  EXPECT_EQ(id.input().manoeuvre_attitude.size(), 200u) << "the manoeuvre's attitudes were dropped";
}

TEST(IdentifierMemoryTest, ARestartedNumberingKeepsItsAttitudes) {
  Identifier id(settings());
  for (std::uint64_t i = 0; i < 3 * Identifier::kRecentAttitudes; ++i) id.onNavigation(i, Quat::Identity());
  for (std::uint64_t i = 0; i < 50; ++i) {
    RawSample s;
    s.array_id = 1;
    s.sequence = i;
    s.phase = Phase::CalibrationManoeuvre;
    id.onNavigation(i, Quat::Identity());
    id.onSample(s);
  }
  EXPECT_EQ(id.input().manoeuvre_attitude.size(), 50u);
}

RecordedTensor tensor(std::uint64_t seq, std::uint64_t version = 0) {
  RecordedTensor t;
  t.sequence = seq;
  t.valid = version > 0;
  t.version = version;
  return t;
}

TEST(RecorderTest, CountsDistinctDuplicatesAndGapsAsTensorsArrive) {
  Recorder r;
  EXPECT_FALSE(r.addTensor(tensor(0)));
  EXPECT_FALSE(r.addTensor(tensor(1)));
  const auto gap = r.addTensor(tensor(5));
  ASSERT_TRUE(gap.has_value());
  EXPECT_EQ(gap->first_missing, 2u);
  EXPECT_EQ(gap->missing, 3u);
  EXPECT_FALSE(r.addTensor(tensor(5)));  // duplicate, no gap
  EXPECT_FALSE(r.addTensor(tensor(0)));  // a new run starts over: no gap
  EXPECT_FALSE(r.addTensor(tensor(1)));
  EXPECT_EQ(r.distinctSequences(), 3u);
  EXPECT_EQ(r.duplicates(), 3u);
  EXPECT_EQ(r.gaps(), 1u);
  EXPECT_EQ(r.missingInGaps(), 3u);
  EXPECT_EQ(r.sequences(6).missing, 3u);
}

TEST(RecorderTest, MinVersionCountsOnlyNewEnoughValidTensors) {
  Recorder r(2);
  r.addTensor(tensor(0, 0));
  r.addTensor(tensor(1, 1));
  r.addTensor(tensor(2, 2));
  r.addTensor(tensor(3, 3));
  r.addTensor(tensor(3, 3));
  EXPECT_EQ(r.distinctSequences(), 2u);
}

}  // namespace
}  // namespace magtensor
