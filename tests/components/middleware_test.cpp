// Middleware layer pieces that need no DDS traffic: config reading, command line, log lines,
// core <-> IDL conversions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "magtensor/dds/config.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/refusals.hpp"

namespace magtensor::dds {
namespace {

std::string writeConfig(const std::string& name, const std::string& body) {
  const auto p = std::filesystem::temp_directory_path() / (std::to_string(getpid()) + "_" + name);
  std::ofstream(p) << body;
  return p.string();
}

const char* kGood = R"(<?xml version="1.0"?>
<magtensor_component type="compensation" name="comp-7">
  <dds domain="17" qos_file="qos/x.xml"/>
  <topic role="tensor" profile="tensor_100hz"/>
  <status period_ms="250"/>
  <compensation>
    <array id="3">
      <sensor index="1" x="0" y="0" z="0"/>
      <sensor index="2" x="0.6" y="0" z="0"/>
      <sensor index="3" x="0" y="0.6" z="0"/>
      <sensor index="4" x="0" y="0" z="0.6"/>
    </array>
  </compensation>
</magtensor_component>
)";

TEST(ConfigTest, ReadsTheCommonPartAndResolvesPathsAgainstTheConfigFile) {
  const auto f = writeConfig("good.xml", kGood);
  XmlConfig xml(f, "compensation");
  const auto c = xml.common();
  EXPECT_EQ(c.name, "comp-7");
  EXPECT_EQ(c.domain, 17);
  EXPECT_EQ(c.qos_file, (std::filesystem::path(f).parent_path() / "qos/x.xml").string());
  EXPECT_EQ(c.status_period_ms, 250);
  EXPECT_EQ(c.topic("tensor").profile, "tensor_100hz");
  EXPECT_EQ(c.topic("tensor").name, "magtensor/tensor");
  EXPECT_EQ(c.topic("calibration").profile, "calibration") << "falls back to the profile by name";
  const auto a = readArray(xml, xml.child(xml.child(xml.root(), "compensation", true), "array", true), c);
  EXPECT_EQ(a.id, 3u);
  EXPECT_EQ(a.positions[3], Vec3(0, 0, 0.6));
  std::filesystem::remove(f);
}

std::string errorOf(const std::string& body, const std::string& type = "compensation") {
  const auto f = writeConfig("bad.xml", body);
  try {
    XmlConfig xml(f, type);
    auto c = xml.common();
    readArray(xml, xml.child(xml.child(xml.root(), "compensation", true), "array", true), c);
  } catch (const ConfigError& e) {
    std::filesystem::remove(f);
    return e.what();
  }
  std::filesystem::remove(f);
  return "";
}

TEST(ConfigTest, ErrorsNameFileLineAndElement) {
  std::string body = kGood;
  const std::string line4 = "<sensor index=\"4\" x=\"0\" y=\"0\" z=\"0.6\"/>";
  body.replace(body.find(line4), line4.size(), "");
  const std::string e1 = errorOf(body);
  EXPECT_NE(e1.find("bad.xml:7: /magtensor_component/compensation/array:"), std::string::npos) << e1;
  EXPECT_NE(e1.find("sensor 4 missing"), std::string::npos) << e1;

  body = kGood;
  body.replace(body.find("x=\"0.6\""), 7, "x=\"abc\"");
  const std::string e2 = errorOf(body);
  EXPECT_NE(e2.find(":9: /magtensor_component/compensation/array/sensor: attribute 'x': 'abc' is not a finite number"),
            std::string::npos) << e2;

  body = kGood;
  body.replace(body.find("role=\"tensor\""), 13, "role=\"tensors\"");
  EXPECT_NE(errorOf(body).find("unknown topic role 'tensors'"), std::string::npos);

  EXPECT_NE(errorOf(kGood, "acquisition").find("type is 'compensation', this program reads 'acquisition'"),
            std::string::npos);
  EXPECT_NE(errorOf("<magtensor_component").find("cannot read config"), std::string::npos);
}

// One check for every full scale, limit and length (compensation, acquisition, localisation,
// calibration_check): file, line, element path, attribute and the value as written.
TEST(ConfigTest, PositiveNumbersAreCheckedWithOneMessage) {
  const auto f = writeConfig("positive.xml", R"(<?xml version="1.0"?>
<magtensor_component type="compensation">
  <dds domain="1"/>
  <compensation>
    <full_scale field_nT="0" gradient_nT_per_m="-3" range_m="1e200" ok="2.5" tiny="1e-300" word="big"/>
  </compensation>
</magtensor_component>
)");
  XmlConfig xml(f, "compensation");
  const auto* e = xml.child(xml.child(xml.root(), "compensation", true), "full_scale", true);
  auto error = [&](const char* name, double max) {
    try {
      xml.positive(e, name, 1.0, max);
    } catch (const ConfigError& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  const std::string at = f + ":5: /magtensor_component/compensation/full_scale: ";
  const double none = std::numeric_limits<double>::max();
  EXPECT_EQ(error("field_nT", none), at + "attribute 'field_nT' must be a positive number, not '0'");
  EXPECT_EQ(error("gradient_nT_per_m", none), at + "attribute 'gradient_nT_per_m' must be a positive number, not '-3'");
  EXPECT_EQ(error("range_m", 1e150), at + "attribute 'range_m' must be a positive number at most 1e+150, not '1e200'");
  EXPECT_EQ(error("word", none), at + "attribute 'word': 'big' is not a finite number");
  EXPECT_EQ(error("ok", none), "");
  EXPECT_EQ(xml.positive(e, "ok", 1.0), 2.5);
  EXPECT_EQ(xml.positive(e, "tiny", 1.0), 1e-300);
  EXPECT_EQ(xml.positive(e, "absent", 7.0), 7.0);  // the default when not given
  EXPECT_EQ(error("range_m", none), "");           // no bound: any finite positive number
  std::filesystem::remove(f);
}

// The episode rule the compensator, the acquisition and the localiser share.
TEST(RefusalEpisodesTest, OneEpisodePerRunOfRefusalsOnAStream) {
  using E = RefusalEpisodes::Episode;
  RefusalEpisodes r;  // quiet run 1: the next valid item ends an episode (the localiser's)
  EXPECT_EQ(r.accept(1), std::nullopt);  // nothing refused: no episode to end
  int starts = 0;
  for (int i = 0; i < 1000; ++i) starts += r.refuse(1);
  EXPECT_EQ(starts, 1);
  EXPECT_TRUE(r.refuse(2));  // another stream has its own episode
  EXPECT_EQ(r.open(), (std::map<std::uint64_t, E>{{1, E{1000, 0, 0}}, {2, E{1, 0, 0}}}));
  EXPECT_EQ(r.accept(1), (E{1000, 0, 1}));
  EXPECT_EQ(r.accept(1), std::nullopt);  // ended once
  EXPECT_TRUE(r.refuse(1));              // the next refusal opens a new one
  EXPECT_EQ(r.accept(2), (E{1, 0, 1}));
  EXPECT_EQ(r.accept(1), (E{1, 0, 1}));
  EXPECT_TRUE(r.open().empty());
  EXPECT_EQ((OutOfScale{"raw[2].y", 2e6, -1e6, 1e6}.describe()), "raw[2].y = 2e+06 outside [-1e+06, 1e+06]");
}

// Hysteresis: a flapping stream (good, bad, good, bad...) is one episode; it ends only at the
// quiet run's last valid item, with the refusals and the valid items between them counted.
TEST(RefusalEpisodesTest, AFlappingStreamIsOneEpisodeEndedOnlyByAQuietRun) {
  using E = RefusalEpisodes::Episode;
  RefusalEpisodes r(100);
  EXPECT_EQ(r.quietRun(), 100u);
  int starts = 0, ends = 0;
  for (int i = 0; i < 1000; ++i) {  // 500 pairs: bad, good
    starts += r.refuse(7);
    ends += r.accept(7).has_value();
    if (i % 100 == 0) starts += r.refuse(8);  // another stream: its own episode
  }
  EXPECT_EQ(starts, 2);
  EXPECT_EQ(ends, 0);
  EXPECT_EQ(r.open().at(7), (E{1000, 999, 1}));
  for (int i = 0; i < 98; ++i) EXPECT_EQ(r.accept(7), std::nullopt);  // 99 in a row: not yet
  EXPECT_EQ(r.open().at(7), (E{1000, 999, 99}));
  EXPECT_FALSE(r.refuse(7));  // a refusal in the quiet run continues the episode, no new warning
  EXPECT_EQ(r.open().at(7), (E{1001, 1098, 0}));
  for (int i = 0; i < 99; ++i) EXPECT_EQ(r.accept(7), std::nullopt);
  EXPECT_EQ(r.accept(7), (E{1001, 1098, 100}));  // the 100th valid item in a row ends it
  EXPECT_EQ(r.accept(7), std::nullopt);
  EXPECT_EQ(r.open(), (std::map<std::uint64_t, E>{{8, E{10, 0, 0}}}));  // stream 7's items never touched it
  EXPECT_TRUE(r.refuse(7));  // after the end, a refusal opens a new episode
  EXPECT_EQ(RefusalEpisodes(0).quietRun(), 1u);
}

// What no reader asked for is a typo, not something to ignore: refused with file, line, element.
std::string unreadErrorOf(const std::string& body) {
  const auto f = writeConfig("unread.xml", body);
  std::string message;
  try {
    XmlConfig xml(f, "compensation");
    auto c = xml.common();
    readArray(xml, xml.child(xml.child(xml.root(), "compensation", true), "array", true), c);
    xml.refuseUnread();
  } catch (const ConfigError& e) {
    message = e.what();
  }
  std::filesystem::remove(f);
  return message;
}

TEST(ConfigTest, RefusesUnknownElementsAndAttributes) {
  EXPECT_EQ(unreadErrorOf(kGood), "") << "everything in the good config is read";

  std::string body = kGood;
  body.replace(body.find("<status"), 7, "<bogus/>\n  <status");
  const std::string e1 = unreadErrorOf(body);
  EXPECT_NE(e1.find("unread.xml:5: /magtensor_component/bogus: unknown element <bogus>"), std::string::npos)
      << e1;

  body = kGood;
  body.replace(body.find("period_ms"), 9, "period_mss");
  const std::string e2 = unreadErrorOf(body);
  EXPECT_NE(e2.find("unread.xml:5: /magtensor_component/status: unknown attribute 'period_mss'"),
            std::string::npos) << e2;

  body = kGood;
  body.replace(body.find("<status period_ms=\"250\"/>"), 24, "<log level=\"loud\"/>");
  EXPECT_NE(unreadErrorOf(body).find("unread.xml:5: /magtensor_component/log:"), std::string::npos)
      << unreadErrorOf(body);
}

TEST(CommandLineTest, OverridesAndRefusesUnknownOptions) {
  CommandLine cli("prog", "summary");
  std::string seen;
  cli.add("--method", "NAME", "m", [&](const std::string& v) { seen = v; });
  const char* argv[] = {"prog", "--config", "c.xml", "--domain", "12", "--method", "joint", "--name", "n"};
  ASSERT_TRUE(cli.parse(9, const_cast<char**>(argv)));
  EXPECT_EQ(cli.config_file, "c.xml");
  EXPECT_EQ(seen, "joint");
  ComponentConfig c;
  cli.applyCommon(c);
  EXPECT_EQ(c.domain, 12);
  EXPECT_EQ(c.name, "n");
  CommandLine bad("prog", "s");
  const char* argv2[] = {"prog", "--config", "c.xml", "--frobnicate", "1"};
  try {
    bad.parse(5, const_cast<char**>(argv2));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown option '--frobnicate'"), std::string::npos);
  }
  const char* argv3[] = {"prog", "--config", "c.xml", "--domain", "300"};
  EXPECT_THROW(CommandLine("p", "s").parse(5, const_cast<char**>(argv3)), ConfigError);
  const char* argv4[] = {"prog", "--domain", "3"};
  EXPECT_THROW(CommandLine("p", "s").parse(3, const_cast<char**>(argv4)), ConfigError) << "--config is required";
}

TEST(LogTest, ValuesAreQuotedWhenNeeded) {
  EXPECT_EQ(logfmtValue("plain"), "plain");
  EXPECT_EQ(logfmtValue("two words"), "\"two words\"");
  EXPECT_EQ(logfmtValue("a=b"), "\"a=b\"");
  EXPECT_EQ(logfmtValue("say \"x\""), "\"say \\\"x\\\"\"");
  EXPECT_EQ(logfmtValue(""), "\"\"");
  EXPECT_EQ(parseLogLevel("warn"), LogLevel::Warn);
  EXPECT_THROW(parseLogLevel("loud"), std::invalid_argument);
}

TEST(ConvertTest, CalibrationRoundTripIsExact) {
  Calibration c;
  c.method = "joint";
  c.kind = CalibrationKind::SensorLevel;
  for (int i = 0; i < 27; ++i) c.ef.E(i / 9, i % 9) = 1e-5 * (i + 1) / 3.0;
  for (int i = 0; i < 9; ++i) c.ef.F(i / 3, i % 3) = -0.1 * i / 7.0;
  for (int s = 0; s < kSensorCount; ++s) {
    c.sensors[s].M = Mat3::Identity() * (1.0 + s / 3.0);
    c.sensors[s].M(0, 2) = 1e-3 / (s + 1);
    c.sensors[s].offset = Vec3(s, -s / 7.0, 0.5);
  }
  c.rank = 12;
  c.parameter_count = 36;
  c.undetermined = {std::vector<double>(36, 1.0 / 6.0), std::vector<double>(36, -1.0 / 6.0)};
  c.pinning = "minimum norm";
  c.residual_rms = 0.125;
  c.samples_used = 450;
  c.solver_status = "Solve_Succeeded";
  c.iterations = 9;
  c.wall_ms = 12.5;
  c.version = 77;
  for (int s = 0; s < kSensorCount; ++s)  // §10 eddy terms (appended fields)
    for (int k = 0; k < 9; ++k) c.eddy[s](k / 3, k % 3) = 1e-4 * (s + 1) + 1e-6 * k;
  c.eddy_sample_period_s = 0.1;
  const auto m = toMsg(c, 4, "identification-joint", 123);
  EXPECT_EQ(m.array_id(), 4u);
  EXPECT_EQ(m.e()[9 * 1 + 4], c.ef.E(1, 4)) << "row-major E";
  EXPECT_EQ(m.f().m()[3 * 2 + 1], c.ef.F(2, 1)) << "row-major F";
  const Calibration r = fromMsg(m);
  EXPECT_EQ(r.method, c.method);
  EXPECT_EQ(r.kind, c.kind);
  EXPECT_EQ(r.ef.E, c.ef.E);
  EXPECT_EQ(r.ef.F, c.ef.F);
  for (int s = 0; s < kSensorCount; ++s) {
    EXPECT_EQ(r.sensors[s].M, c.sensors[s].M);
    EXPECT_EQ(r.sensors[s].offset, c.sensors[s].offset);
  }
  EXPECT_EQ(r.undetermined, c.undetermined);
  for (int s = 0; s < kSensorCount; ++s) EXPECT_EQ(r.eddy[s], c.eddy[s]) << "eddy " << s;
  EXPECT_EQ(r.eddy_sample_period_s, 0.1);
  EXPECT_EQ(r.rank, 12);
  EXPECT_EQ(r.version, 77u);
  EXPECT_EQ(r.pinning, c.pinning);
  EXPECT_EQ(r.solver_status, c.solver_status);
  EXPECT_EQ(r.samples_used, 450u);
}

TEST(ConvertTest, RawSampleAndNavigationCarryEverything) {
  RawSample s;
  s.array_id = 2;
  s.sequence = 99;
  s.timestamp_ns = -5;
  s.phase = Phase::CalibrationManoeuvre;
  for (int i = 0; i < kSensorCount; ++i) s.raw[i] = Vec3(1.0 / (i + 3), 2e4 + i, -M_PI * i);
  s.pose.position = Vec3(1, 2, 3);
  s.pose.attitude = attitudeFromEuler(0.1, 0.2, 0.3);
  const RawSample r = fromMsg(toRawMsg(s));
  EXPECT_EQ(r.array_id, 2u);
  EXPECT_EQ(r.sequence, 99u);
  EXPECT_EQ(r.timestamp_ns, -5);
  EXPECT_EQ(r.phase, Phase::CalibrationManoeuvre);
  for (int i = 0; i < kSensorCount; ++i) EXPECT_EQ(r.raw[i], s.raw[i]);
  const auto nav = toNavigationMsg(s);
  EXPECT_EQ(nav.sequence_number(), 99u);
  EXPECT_EQ(fromMsg(nav.position()), s.pose.position);
  EXPECT_EQ(fromMsg(nav.attitude()).coeffs(), s.pose.attitude.coeffs());
}

}  // namespace
}  // namespace magtensor::dds
