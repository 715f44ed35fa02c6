// Host manifests, heartbeat tracking and systemd units, without DDS traffic.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "magtensor/dds/config.hpp"
#include "magtensor/dds/heartbeat.hpp"
#include "manifest.hpp"
#include "systemd_units.hpp"

namespace fs = std::filesystem;
using magtensor::dds::HeartbeatEvent;
using magtensor::dds::HeartbeatTracker;
using namespace magtensor::launch;

namespace {
const std::string kHosts = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/hosts/";
const std::string kBin = MAGTENSOR_BIN_DIR;

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
  return s;
}

// A manifest in the test's temporary directory, unique per test process; "../" in the texts
// below stands for the source tree's deploy/ folder.
class BadManifest : public ::testing::Test {
 protected:
  std::string write(std::string text) {
    path_ = ::testing::TempDir() + "magtensor-manifest-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".xml";
    const std::string deploy = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/";
    for (std::size_t at; (at = text.find("\"../")) != std::string::npos;) text.replace(at + 1, 3, deploy);
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override {
    if (!path_.empty()) fs::remove(path_);
  }
  // The error of loading `text`: must name the file and `line`, and contain `reason`.
  void expectRefused(const std::string& text, int line, const std::string& reason) {
    const std::string file = write(text);
    try {
      loadManifest(file, kBin);
      FAIL() << "accepted: " << text;
    } catch (const ManifestError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file + ":" + std::to_string(line) + ":", 0), 0u) << what;
      EXPECT_NE(what.find(reason), std::string::npos) << what;
    }
  }
  std::string path_;
};

const char* kHead = "<?xml version=\"1.0\"?>\n<magtensor_host name=\"h\">\n";  // lines 1-2
}  // namespace

TEST(Manifest, EveryShippedManifestLoads) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(kHosts)) {
    if (e.path().extension() != ".xml") continue;
    SCOPED_TRACE(e.path().string());
    const auto m = loadManifest(e.path().string(), kBin);
    EXPECT_FALSE(m.components.empty());
    ++n;
  }
  EXPECT_EQ(n, 10);  // single-host + 3 x three-host variants
}

TEST(Manifest, SingleHostRunsEverythingConsumersFirst) {
  const auto m = loadManifest(kHosts + "single-host.xml", kBin);
  EXPECT_EQ(m.host, "vehicle");
  EXPECT_EQ(m.discovery.mode, "multicast");
  std::vector<std::string> names;
  for (const auto& c : m.components) names.push_back(c.name);
  EXPECT_EQ(joined(names), "monitor recorder localisation compensation identification acquisition");
  const auto* acq = m.find("acquisition");
  ASSERT_NE(acq, nullptr);
  EXPECT_EQ(acq->type, "acquisition");
  EXPECT_EQ(acq->program, kBin + "/magtensor-acquisition");
  EXPECT_EQ(acq->participant_profile, "magtensor_participant");
  const std::string cmd = joined(m.commandLine(*acq));
  EXPECT_NE(cmd.find("--config " + fs::path(kHosts + "../config/acquisition.xml").lexically_normal().string()),
            std::string::npos) << cmd;
  EXPECT_NE(cmd.find("--name acquisition --host vehicle --domain 0"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find("--wait-readers raw_sample=2,navigation=2"), std::string::npos) << cmd;
  // <arg path=...> is relative to the manifest.
  const std::string rec = joined(m.commandLine(*m.find("recorder")));
  EXPECT_NE(rec.find("--scenario " + fs::path(kHosts + "../scenarios/paper.xml").lexically_normal().string()),
            std::string::npos) << rec;
}

TEST(Manifest, UnicastPassesEveryPeerAndTheUnicastProfile) {
  const auto m = loadManifest(kHosts + "three-host-unicast/mission.xml", kBin);
  ASSERT_EQ(m.components.size(), 2u);
  const std::string cmd = joined(m.commandLine(m.components[0]));
  EXPECT_NE(cmd.find("--participant-profile magtensor_participant_unicast --discovery unicast "
                     "--peers 10.77.0.1,10.77.0.2,10.77.0.3"), std::string::npos) << cmd;
}

TEST(Manifest, DiscoveryServerHostRunsTheServerFirst) {
  const auto m = loadManifest(kHosts + "three-host-server/mission.xml", kBin);
  ASSERT_EQ(m.components.size(), 3u);
  EXPECT_EQ(m.components[0].name, "discovery-server");
  const std::string server = joined(m.commandLine(m.components[0]));
  EXPECT_NE(server.find("fastdds discovery -i 0 -l 10.77.0.2 -p 11811"), std::string::npos) << server;
  const std::string comp = joined(m.commandLine(m.components[1]));
  EXPECT_NE(comp.find("--participant-profile magtensor_participant_discovery_client --discovery server "
                      "--discovery-server 0@10.77.0.2:11811"), std::string::npos) << comp;
  // The other hosts are clients only.
  EXPECT_EQ(loadManifest(kHosts + "three-host-server/payload.xml", kBin).components.size(), 3u);
  EXPECT_EQ(loadManifest(kHosts + "three-host-server/payload.xml", kBin).components[0].name, "monitor");
}

TEST_F(BadManifest, MalformedXmlNamesTheLine) {
  expectRefused(std::string(kHead) + "  <dds domain=\"0\" qos_file=\"../qos/magtensor.xml\">\n</magtensor_host>\n", 3,
                "cannot read manifest");
}
TEST_F(BadManifest, UnknownAttribute) {
  expectRefused(std::string(kHead) + "  <dds domain=\"0\" qos_file=\"../qos/magtensor.xml\" domian=\"3\"/>\n</magtensor_host>\n", 3,
                "unknown attribute 'domian'");
}
TEST_F(BadManifest, MissingConfigFile) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n"
                "  <component name=\"c\" config=\"../config/nope.xml\"/>\n</magtensor_host>\n", 4,
                "/deploy/config/nope.xml': no such file");
}
TEST_F(BadManifest, DuplicateComponentName) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n"
                "  <component name=\"c\" config=\"../config/compensation.xml\"/>\n"
                "  <component name=\"c\" config=\"../config/monitor.xml\"/>\n</magtensor_host>\n", 5,
                "component name 'c' given twice");
}
TEST_F(BadManifest, UnicastWithoutPeers) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n  <discovery mode=\"unicast\"/>\n"
                "  <component name=\"c\" config=\"../config/compensation.xml\"/>\n</magtensor_host>\n", 4,
                "needs at least one <peer");
}
TEST_F(BadManifest, PeerNotAnAddress) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n  <discovery mode=\"unicast\">\n"
                "    <peer address=\"mission.local\"/>\n  </discovery>\n</magtensor_host>\n", 5,
                "not an IPv4 address");
}
TEST_F(BadManifest, UnknownDiscoveryMode) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n  <discovery mode=\"broadcast\"/>\n"
                "</magtensor_host>\n", 4, "mode must be multicast, unicast or server");
}
TEST_F(BadManifest, ProgramNotFound) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n"
                "  <component name=\"c\" config=\"../config/compensation.xml\" program=\"magtensor-nope\"/>\n"
                "</magtensor_host>\n", 4, "program 'magtensor-nope' not found");
}
TEST_F(BadManifest, NotAComponentConfig) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n"
                "  <component name=\"c\" config=\"../qos/magtensor.xml\"/>\n</magtensor_host>\n", 4,
                "is not a magtensor component config");
}
TEST_F(BadManifest, DomainOutOfRange) {
  expectRefused(std::string(kHead) + "  <dds domain=\"300\" qos_file=\"../qos/magtensor.xml\"/>\n</magtensor_host>\n", 3,
                "'domain' must be an integer in 0..232");
}
TEST_F(BadManifest, NoComponent) {
  expectRefused(std::string(kHead) + "  <dds qos_file=\"../qos/magtensor.xml\"/>\n</magtensor_host>\n", 2,
                "no <component>");
}

TEST(Heartbeat, GoneAfterTwoAndAHalfOwnPeriodsNotBefore) {
  HeartbeatTracker t(2.5);
  const auto t0 = HeartbeatTracker::Clock::now();
  using std::chrono::milliseconds;
  auto ev = t.onStatus("compensation", "mission", 42, "running", "", 1000, t0);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, HeartbeatEvent::Kind::Appeared);
  EXPECT_EQ(ev[0].host, "mission");
  EXPECT_TRUE(t.onStatus("compensation", "mission", 42, "running", "", 1000, t0 + milliseconds(1000)).empty());
  EXPECT_TRUE(t.check(t0 + milliseconds(3499)).empty());
  ev = t.check(t0 + milliseconds(3500));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, HeartbeatEvent::Kind::Gone);
  EXPECT_EQ(ev[0].name, "compensation");
  EXPECT_EQ(ev[0].host, "mission");
  EXPECT_EQ(ev[0].silent_ms, 2500);
  EXPECT_TRUE(t.check(t0 + milliseconds(9000)).empty());  // reported once
  ev = t.onStatus("compensation", "mission", 42, "running", "", 1000, t0 + milliseconds(12000));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, HeartbeatEvent::Kind::Returned);
  EXPECT_EQ(ev[0].silent_ms, 11000);
}

TEST(Heartbeat, PeriodIsTheComponentsOwn) {
  HeartbeatTracker t(2.5);
  const auto t0 = HeartbeatTracker::Clock::now();
  using std::chrono::milliseconds;
  t.onStatus("fast", "a", 1, "running", "", 200, t0);
  t.onStatus("slow", "b", 2, "running", "", 4000, t0);
  auto ev = t.check(t0 + milliseconds(600));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].name, "fast");
  EXPECT_TRUE(t.check(t0 + milliseconds(9999)).empty());  // slow: at 2.5 x 4 s
  EXPECT_EQ(t.check(t0 + milliseconds(10000)).size(), 1u);
  EXPECT_EQ(t.alive().size(), 0u);
}

TEST(Heartbeat, RestartStateChangeAndCleanStop) {
  HeartbeatTracker t(2.5);
  const auto t0 = HeartbeatTracker::Clock::now();
  using std::chrono::milliseconds;
  t.onStatus("c", "mission", 1, "running", "", 1000, t0);
  auto ev = t.onStatus("c", "mission", 2, "starting", "", 1000, t0 + milliseconds(800));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, HeartbeatEvent::Kind::Restarted);
  EXPECT_EQ(ev[0].pid, 2);
  ev = t.onStatus("c", "mission", 2, "running", "calibration 1", 1000, t0 + milliseconds(900));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, HeartbeatEvent::Kind::State);
  EXPECT_EQ(ev[0].state, "running");
  t.onStatus("c", "mission", 2, "stopping", "shutting down", 1000, t0 + milliseconds(1000));
  ev = t.check(t0 + milliseconds(4000));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, HeartbeatEvent::Kind::Stopped);  // said goodbye: not a failure
}

TEST(Discovery, PeerAndServerListsAreChecked) {
  using magtensor::dds::ConfigError;
  EXPECT_EQ(magtensor::dds::parsePeerList("10.0.0.1,10.0.0.2").size(), 2u);
  EXPECT_THROW(magtensor::dds::parsePeerList("10.0.0.256"), ConfigError);
  EXPECT_THROW(magtensor::dds::parsePeerList(""), ConfigError);
  const auto s = magtensor::dds::parseServerList("3@10.0.0.2:11900,10.0.0.3");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].id, 3);
  EXPECT_EQ(s[0].port, 11900);
  EXPECT_EQ(s[1].id, 0);
  EXPECT_EQ(s[1].port, 11811);
  EXPECT_THROW(magtensor::dds::parseServerList("10.0.0.2:0"), ConfigError);
  EXPECT_THROW(magtensor::dds::parseServerList("x@10.0.0.2"), ConfigError);
}

TEST(Discovery, CommandLineRefusesIncompleteModes) {
  using magtensor::dds::CommandLine;
  auto parse = [](std::vector<std::string> args) {
    CommandLine cli("p", "s");
    std::vector<char*> argv{const_cast<char*>("p")};
    for (auto& a : args) argv.push_back(a.data());
    return cli.parse(static_cast<int>(argv.size()), argv.data());
  };
  EXPECT_THROW(parse({"--config", "x.xml", "--discovery", "unicast"}), magtensor::dds::ConfigError);
  EXPECT_THROW(parse({"--config", "x.xml", "--discovery", "server"}), magtensor::dds::ConfigError);
  EXPECT_THROW(parse({"--config", "x.xml", "--discovery", "carrier-pigeon"}), magtensor::dds::ConfigError);
  EXPECT_THROW(parse({"--config", "x.xml", "--peers", "10.0.0.1"}), magtensor::dds::ConfigError);
  EXPECT_TRUE(parse({"--config", "x.xml", "--discovery", "unicast", "--peers", "10.0.0.1", "--host", "h"}));
}

TEST(Systemd, UnitsMatchTheManifest) {
  const auto m = loadManifest(kHosts + "three-host/mission.xml", kBin);
  const auto units = systemdUnits(m, "/usr/bin/magtensor-launch", "/etc/magtensor/host.xml");
  ASSERT_EQ(units.size(), 4u);  // template, target, one drop-in per component
  const auto& t = units.at("magtensor@.service");
  EXPECT_NE(t.find("ExecStart=/usr/bin/magtensor-launch --exec %i /etc/magtensor/host.xml"), std::string::npos);
  EXPECT_NE(t.find("Restart=on-failure"), std::string::npos);
  EXPECT_NE(t.find("StartLimitBurst=6"), std::string::npos);  // first start + limit 5
  EXPECT_NE(t.find("StartLimitIntervalSec=60"), std::string::npos);
  EXPECT_NE(t.find("StandardError=journal"), std::string::npos);
  EXPECT_NE(units.at("magtensor.target").find("Wants=magtensor@compensation.service magtensor@identification.service"),
            std::string::npos);
  // Manifest order: identification after compensation (so systemd stops it first).
  EXPECT_NE(units.at("magtensor@identification.service.d/10-manifest.conf").find("After=magtensor@compensation.service"),
            std::string::npos);
  EXPECT_EQ(units.at("magtensor@compensation.service.d/10-manifest.conf").find("After="), std::string::npos);
}

TEST(Clock, OffsetAboveTheBoundIsReportedOncePerExcursion) {
  magtensor::dds::ClockOffsetCheck c(50.0);
  // A late history sample (400 ms old) among live ones is latency, not a clock.
  EXPECT_FALSE(c.observe("mission", 400.0).first);
  EXPECT_FALSE(c.observe("mission", 0.6).first);
  auto r = c.observe("mission", 0.4);
  EXPECT_TRUE(r.first);
  EXPECT_FALSE(r.exceeded);
  EXPECT_DOUBLE_EQ(r.offset_ms, 0.4);
  // The clock jumps 80 ms: judged once the window holds only offset samples.
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(c.observe("mission", 80.0 + i).exceeded) << i;
  r = c.observe("mission", 80.0);
  EXPECT_TRUE(r.exceeded);
  EXPECT_DOUBLE_EQ(r.offset_ms, 80.0);
  EXPECT_FALSE(c.observe("mission", 90.0).exceeded) << "still above: not repeated";
  r = c.observe("mission", 3.0);
  EXPECT_TRUE(r.recovered);
  // A clock behind counts too; each host on its own.
  for (int i = 0; i < 2; ++i) c.observe("sensor", -120.0);
  r = c.observe("sensor", -130.0);
  EXPECT_TRUE(r.first && r.exceeded);
  EXPECT_DOUBLE_EQ(r.offset_ms, -120.0);
}
