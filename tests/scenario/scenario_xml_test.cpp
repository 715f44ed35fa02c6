// Scenario XML reader: the reference scenario carries every number of METHOD §8 into the
// Scenario struct; malformed files are refused naming file, line and element; units convert.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>

#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }
double mm(double v) { return v * 1e-3; }

const std::string kScenarioDir = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/";

std::string readText(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void expectVecNear(const Vec3& actual, const Vec3& expected, double tol, const std::string& what) {
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(actual[k], expected[k], tol) << what << " component " << k + 1;
}

// --- (1) the reference scenario against METHOD §8 ------------------------------------------

// METHOD §8 Table 1, one row per sensor, in the units printed there.
struct Table1Row {
  Vec3 nonorthogonality_deg;  // ψ θ φ
  Vec3 scale;                 // s_x s_y s_z
  Vec3 offset_nT;             // C_x C_y C_z
  Vec3 misalignment_deg;      // α β γ
};
const Table1Row kTable1[4] = {
    {{0.174, -0.280, 0.542}, {0.001, -0.011, 0.010}, {0.081, -0.268, 0.478}, {0.081, 0.268, -0.478}},
    {{-0.234, 0.382, 0.232}, {-0.013, 0.001, 0.009}, {-0.356, 0.129, 0.357}, {0.159, -0.684, -0.456}},
    {{0.294, -0.186, -0.732}, {0.010, -0.013, -0.008}, {0.278, -0.482, -0.314}, {-0.239, -0.474, 0.116}},
    {{0.114, 0.375, 0.382}, {-0.012, -0.010, 0.006}, {0.463, 0.265, 0.105}, {-0.126, 0.364, 0.260}},
};
// §8: installation-centre errors d_i − d_1 (mm), with d_1 = 0.
const Vec3 kInstallation_mm[4] = {
    {0, 0, 0}, {0.346, 0.172, 0.181}, {0.025, 0.338, 0.121}, {-0.297, -0.480, 0.332}};

TEST(PaperScenario, EverySensorNumberOfSection8ReachesTheScenario) {
  const Scenario s = loadScenarioFile(kScenarioDir + "paper.xml");
  for (int i = 0; i < 4; ++i) {
    const std::string who = "sensor " + std::to_string(i + 1);
    const SensorErrors& e = s.sensors[i].errors;
    const Table1Row& t = kTable1[i];
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(e.nonorthogonality[k], deg(t.nonorthogonality_deg[k]), 1e-15) << who << " ψθφ " << k;
      EXPECT_NEAR(e.scale[k], t.scale[k], 1e-15) << who << " scale " << k;
      EXPECT_NEAR(e.offset[k], t.offset_nT[k], 1e-15) << who << " offset " << k;
      EXPECT_NEAR(e.misalignment[k], deg(t.misalignment_deg[k]), 1e-15) << who << " αβγ " << k;
      EXPECT_NEAR(s.sensors[i].installation_error[k], mm(kInstallation_mm[i][k]), 1e-15)
          << who << " d " << k;
    }
  }
}

TEST(PaperScenario, GeometryEnvironmentAndRunParametersAreThoseOfSection8) {
  const Scenario s = loadScenarioFile(kScenarioDir + "paper.xml");
  EXPECT_EQ(s.name, "paper");
  EXPECT_EQ(s.source, kScenarioDir + "paper.xml");

  // Right-angle tetrahedron, L = 1.0 m: r1 at the origin, r2..r4 on x, y, z.
  const double L = 1.0;
  expectVecNear(s.sensors[0].position, Vec3::Zero(), 0, "r1");
  expectVecNear(s.sensors[1].position, L * Vec3::UnitX(), 0, "r2");
  expectVecNear(s.sensors[2].position, L * Vec3::UnitY(), 0, "r3");
  expectVecNear(s.sensors[3].position, L * Vec3::UnitZ(), 0, "r4");

  // §8 error ranges.
  EXPECT_NEAR(s.error_ranges.nonorthogonality, deg(1.0), 1e-15);
  EXPECT_NEAR(s.error_ranges.scale, 0.02, 1e-15);
  EXPECT_NEAR(s.error_ranges.offset, 0.5, 1e-15);
  EXPECT_NEAR(s.error_ranges.misalignment, deg(1.0), 1e-15);
  EXPECT_NEAR(s.error_ranges.installation, mm(0.5), 1e-15);

  expectVecNear(s.environment.earth_field, Vec3(20000, 1000, 45000), 0, "Earth field");
  ASSERT_EQ(s.environment.dipoles.size(), 1u);
  expectVecNear(s.environment.dipoles[0].position, Vec3::Zero(), 0, "dipole position");
  expectVecNear(s.environment.dipoles[0].moment, Vec3(4e6, 0, 0), 0, "dipole moment");
  EXPECT_DOUBLE_EQ(s.noise_nT, 0.05);
  EXPECT_DOUBLE_EQ(s.sample_rate_hz, 10.0);

  // Segments: the manoeuvre (≥ 400 samples, 3 km away, ±30° pitch and roll), then the pass.
  ASSERT_EQ(s.segments.size(), 2u);
  const Segment& man = s.segments[0];
  EXPECT_EQ(man.name, "manoeuvre");
  EXPECT_EQ(man.phase, Phase::CalibrationManoeuvre);
  EXPECT_EQ(man.samples, 400u);
  const auto* m = std::get_if<UniformFieldManoeuvre>(&man.path);
  ASSERT_NE(m, nullptr);
  EXPECT_GE((m->centre - s.environment.dipoles[0].position).norm(), 3000.0);
  EXPECT_NEAR(m->heading_min, 0.0, 1e-15);
  EXPECT_NEAR(m->heading_max, deg(360), 1e-15);
  EXPECT_NEAR(m->pitch_min, deg(-30), 1e-15);
  EXPECT_NEAR(m->pitch_max, deg(30), 1e-15);
  EXPECT_NEAR(m->roll_min, deg(-30), 1e-15);
  EXPECT_NEAR(m->roll_max, deg(30), 1e-15);

  const Segment& pass = s.segments[1];
  EXPECT_EQ(pass.name, "pass");
  EXPECT_EQ(pass.samples, 250u);
  const auto* p = std::get_if<StraightPass>(&pass.path);
  ASSERT_NE(p, nullptr);
  expectVecNear(p->start, Vec3(-100, 30, 20), 0, "pass start");
  expectVecNear(p->end, Vec3(100, 30, 20), 0, "pass end");
  EXPECT_LT(p->attitude.angularDistance(Quat::Identity()), 1e-15) << "body axes = world axes";
  EXPECT_EQ(s.totalSamples(), 650u);

  // §8: the first 50 pass points identify, the other 200 are scored.
  ASSERT_TRUE(s.evaluation.manoeuvre_segment.has_value());
  EXPECT_EQ(*s.evaluation.manoeuvre_segment, "manoeuvre");
  ASSERT_TRUE(s.evaluation.target_window.has_value());
  EXPECT_EQ(s.evaluation.target_window->segment, "pass");
  EXPECT_EQ(s.evaluation.target_window->first, 0u);
  EXPECT_EQ(s.evaluation.target_window->count, 50u);
  EXPECT_EQ(s.evaluation.score.segment, "pass");
  EXPECT_EQ(s.evaluation.score.first, 50u);
  EXPECT_EQ(s.evaluation.score.count, 200u);
  EXPECT_EQ(s.evaluation.target_window->count + s.evaluation.score.count, pass.samples);
}

// --- (2) the second scenario ---------------------------------------------------------------

TEST(EquilateralScenario, ParsesAndAllSixEdgesAre0p6m) {
  const Scenario s = loadScenarioFile(kScenarioDir + "equilateral.xml");
  int edges = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j, ++edges)
      EXPECT_NEAR((s.sensors[i].position - s.sensors[j].position).norm(), 0.6, 1e-12)
          << "edge " << i + 1 << "-" << j + 1;
  EXPECT_EQ(edges, 6);
  expectVecNear(s.sensors[0].position, Vec3::Zero(), 0, "r1");

  ASSERT_EQ(s.segments.size(), 2u);
  const auto* m = std::get_if<UniformFieldManoeuvre>(&s.segments[0].path);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(s.segments[0].samples, 400u);
  ASSERT_EQ(s.environment.dipoles.size(), 1u);
  const Vec3 target = s.environment.dipoles[0].position;
  EXPECT_GE((m->centre - target).norm(), 3000.0);

  // A curved survey: the heading changes, and the path comes within 30-40 m of the dipole.
  const auto* w = std::get_if<WaypointPath>(&s.segments[1].path);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(s.segments[1].samples, 250u);
  ASSERT_GE(w->waypoints.size(), 3u);
  double closest = 1e300;
  for (const auto& wp : w->waypoints) closest = std::min(closest, (wp.position - target).norm());
  EXPECT_GT(closest, 30.0);
  EXPECT_LT(closest, 40.0);
  const Vec3 first_heading = w->waypoints.front().attitude * Vec3::UnitX();
  const Vec3 last_heading = w->waypoints.back().attitude * Vec3::UnitX();
  EXPECT_GT(std::acos(first_heading.dot(last_heading)), deg(45)) << "heading should change";

  EXPECT_EQ(s.evaluation.target_window->segment, s.segments[1].name);
  EXPECT_EQ(s.evaluation.target_window->count, 50u);
  EXPECT_EQ(s.evaluation.score.first, 50u);
  EXPECT_EQ(s.evaluation.score.count, 200u);
}

// --- (3) malformed scenarios ---------------------------------------------------------------

int lineOf(const std::string& text, const std::string& marker) {
  const auto pos = text.find(marker);
  if (pos == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

struct BadCase {
  const char* label;
  std::string find;     // text of paper.xml to change (must be present)
  std::string replace;  // with this
  std::string element;  // ScenarioError::element() expected
  std::string line_at;  // the error's line is the line of this text in the mutated file
  std::string says;     // a phrase the message must contain
};

std::string sensorBlock(const std::string& text, int id) {
  const std::string open = "<sensor id=\"" + std::to_string(id) + "\">";
  const auto b = text.find(open);
  const auto e = text.find("</sensor>", b);
  if (b == std::string::npos || e == std::string::npos) return "(sensor block not found)";
  return text.substr(b, e + 9 - b);
}

TEST(MalformedScenario, IsRefusedNamingLineAndElement) {
  const std::string paper = readText(kScenarioDir + "paper.xml");
  ASSERT_NO_THROW(parseScenarioXml(paper, "paper.xml"));

  const std::vector<BadCase> cases = {
      {"missing element", "<scale>0.001 -0.011 0.010</scale>", "",
       "scenario/array/sensor[1]/scale", "<sensor id=\"1\">", "missing element <scale>"},
      {"missing unit", "<offset unit=\"nT\">-0.356", "<offset>-0.356",
       "scenario/array/sensor[2]/offset", "<offset>-0.356", "missing attribute 'unit'"},
      {"wrong unit", "<position unit=\"m\">0 1.0 0</position>",
       "<position unit=\"furlong\">0 1.0 0</position>", "scenario/array/sensor[3]/position",
       "furlong", "unknown unit 'furlong' for a length (accepted: m, mm)"},
      {"NaN", "<noise unit=\"nT\">0.05</noise>", "<noise unit=\"nT\">NaN</noise>",
       "scenario/noise", "<noise", "'NaN' is not a finite number"},
      {"infinity", "4e6 0 0", "inf 0 0", "scenario/environment/dipole[1]/moment", "inf 0 0",
       "'inf' is not a finite number"},
      {"non-numeric", "20000 1000 45000", "20000 abc 45000", "scenario/environment/earth_field",
       "abc", "'abc' is not a number"},
      {"two signs", "20000 1000 45000", "20000 +-1000 45000", "scenario/environment/earth_field",
       "+-1000", "'+-1000' is not a number"},
      {"number with unit glued on", "20000 1000 45000", "20000 1000 45000nT",
       "scenario/environment/earth_field", "45000nT", "'45000nT' is not a number"},
      {"2 numbers instead of 3", "<scale>-0.013 0.001 0.009</scale>", "<scale>-0.013 0.001</scale>",
       "scenario/array/sensor[2]/scale", "<scale>-0.013 0.001<", "expected 3 numbers, got 2"},
      {"unknown element", "<scale>-0.012 -0.010 0.006</scale>",
       "<scale>-0.012 -0.010 0.006</scale><scael>0 0 0</scael>",
       "scenario/array/sensor[4]/scael", "<scael>", "unknown element"},
      {"unknown attribute", "<noise unit=\"nT\">", "<noise unit=\"nT\" sigma=\"1\">",
       "scenario/noise", "sigma", "unknown attribute 'sigma'"},
      {"unit on a dimensionless value", "<scale>0.02</scale>", "<scale unit=\"ppm\">0.02</scale>",
       "scenario/error_ranges/scale", "ppm", "unknown attribute 'unit'"},
      {"unknown segment in evaluation", "<score segment=\"pass\"", "<score segment=\"passs\"",
       "scenario/evaluation/score", "passs", "unknown segment 'passs'"},
      {"range past the end", "first=\"50\" count=\"200\"", "first=\"50\" count=\"201\"",
       "scenario/evaluation/score", "count=\"201\"", "past the end of segment 'pass'"},
      {"duplicate sensor id", "<sensor id=\"4\">", "<sensor id=\"3\">",
       "scenario/array/sensor[3]", "<sensor id=\"3\">\n      <position unit=\"m\">0 0 1.0",
       "duplicate sensor id 3"},
      {"missing sensor", sensorBlock(paper, 4), "", "scenario/array", "<array>",
       "missing <sensor id=\"4\">"},
      {"sensor id out of range", "<sensor id=\"4\">", "<sensor id=\"5\">", "scenario/array/sensor",
       "id=\"5\"", "out of range"},
      {"degenerate geometry", "<position unit=\"m\">0 0 1.0</position>",
       "<position unit=\"m\">1 1 0</position>", "scenario/array", "<array>",
       "sensor positions unusable"},
      {"negative noise", "<noise unit=\"nT\">0.05</noise>", "<noise unit=\"nT\">-0.05</noise>",
       "scenario/noise", "<noise", "must not be negative"},
      {"zero samples", "samples=\"400\"", "samples=\"0\"",
       "scenario/trajectory/uniform_field_manoeuvre[manoeuvre]", "samples=\"0\"",
       "samples must be at least 1"},
      {"negative samples", "samples=\"250\"", "samples=\"-250\"",
       "scenario/trajectory/straight_pass[pass]", "samples=\"-250\"", "not an unsigned integer"},
      {"unknown phase", "phase=\"survey\"", "phase=\"surveying\"",
       "scenario/trajectory/straight_pass[pass]", "surveying", "unknown phase 'surveying'"},
      {"duplicate segment name", "name=\"pass\"", "name=\"manoeuvre\"",
       "scenario/trajectory/straight_pass[manoeuvre]", "<straight_pass",
       "duplicate segment name 'manoeuvre'"},
      {"error outside declared range", "0.294 -0.186 -0.732", "0.294 -0.186 -1.732",
       "scenario/array/sensor[3]/nonorthogonality", "-1.732", "outside the declared bound"},
      {"wrong frame", "frame=\"NED\"", "frame=\"ENU\"", "scenario/environment/earth_field",
       "ENU", "unknown frame 'ENU'"},
      {"pitch range beyond 90 deg", "<pitch_range unit=\"deg\">-30 30",
       "<pitch_range unit=\"deg\">-30 95",
       "scenario/trajectory/uniform_field_manoeuvre[manoeuvre]/pitch_range", "-30 95",
       "outside [-90, 90] deg"},
      {"missing section", "<sample_rate unit=\"Hz\">10</sample_rate>", "", "scenario/sample_rate",
       "<scenario ", "missing element <sample_rate>"},
      {"repeated element", "<seed>2683</seed>", "<seed>2683</seed><seed>1</seed>", "scenario/seed",
       "<seed>1", "given more than once"},
      {"stray text", "<array>", "<array>oops", "scenario/array", "oops", "unexpected text 'oops'"},
      {"manoeuvre plan on a survey segment", "<manoeuvre segment=\"manoeuvre\"/>",
       "<manoeuvre segment=\"pass\"/>", "scenario/evaluation/manoeuvre",
       "<manoeuvre segment=\"pass\"", "expected calibration_manoeuvre"},
      // XML-level problems: tinyxml2 reports the line.
      {"unclosed element", "</environment>", "", "document", "<environment>",
       "not well-formed XML (XML_ERROR_MISMATCHED_ELEMENT: XMLElement name=environment)"},
      {"broken tag", "<seed>2683</seed>", "<seed>2683</seed", "document", "<seed>",
       "not well-formed XML"},
  };

  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.label);
    const auto pos = paper.find(c.find);
    ASSERT_NE(pos, std::string::npos) << "paper.xml no longer contains: " << c.find;
    std::string text = paper;
    text.replace(pos, c.find.size(), c.replace);
    const int line = lineOf(text, c.line_at);
    ASSERT_GT(line, 0) << "marker not in mutated text: " << c.line_at;
    try {
      parseScenarioXml(text, "paper.xml");
      ADD_FAILURE() << "accepted a scenario with: " << c.label;
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), "paper.xml");
      EXPECT_EQ(e.element(), c.element) << what;
      EXPECT_EQ(e.line(), line) << what;
      EXPECT_EQ(what.rfind("paper.xml:" + std::to_string(line) + ": " + c.element + ": ", 0), 0u)
          << what;
      EXPECT_NE(what.find(c.says), std::string::npos) << what;
    }
  }
}

TEST(MalformedScenario, MessageFormatIsFileLineElementProblem) {
  std::string text = readText(kScenarioDir + "paper.xml");
  const std::string bad = "<scale>-0.013 0.001</scale>";
  text.replace(text.find("<scale>-0.013 0.001 0.009</scale>"), 33, bad);
  try {
    parseScenarioXml(text, "paper.xml");
    FAIL() << "accepted 2 numbers for a 3-vector";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "paper.xml:" + std::to_string(lineOf(text, bad)) +
                                         ": scenario/array/sensor[2]/scale: expected 3 numbers, got 2");
  }
}

TEST(MalformedScenario, EmptyOrNonXmlDocumentIsRefused) {
  const std::vector<std::string> texts = {"", "   \n", "this is not a scenario",
                                          "<scenario name=\"x\""};
  for (const std::string& text : texts) {
    SCOPED_TRACE("text: '" + text + "'");
    try {
      parseScenarioXml(text, "bad.xml");
      ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.file(), "bad.xml");
      EXPECT_EQ(e.element(), "document") << e.what();
      EXPECT_GE(e.line(), 1) << e.what();
    }
  }
}

TEST(MalformedScenario, WrongRootElementIsNamed) {
  try {
    parseScenarioXml("<?xml version=\"1.0\"?>\n<scenery name=\"x\"/>", "bad.xml");
    FAIL() << "accepted <scenery>";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.element(), "scenery");
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("root element must be <scenario>"), std::string::npos);
  }
}

TEST(MalformedScenario, MissingFileIsRefusedNamingIt) {
  const std::string path = kScenarioDir + "no-such-scenario.xml";
  try {
    loadScenarioFile(path);
    FAIL() << "loaded a missing file";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST(ScenarioSpellings, SignsExponentsLayoutCommentsAndSensorOrderAreAccepted) {
  const std::string paper = readText(kScenarioDir + "paper.xml");
  std::string text = paper;
  auto replace = [&text](const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
  };
  replace("20000 1000 45000", "\n  +2e4\t1000 <!-- east -->\n 45000.0 ");
  // Sensor 4 first: sensors are matched by id, not by order.
  const std::string s4 = sensorBlock(text, 4);
  replace(s4, "");
  replace("<sensor id=\"1\">", s4 + "\n<sensor id=\"1\">");
  ASSERT_LT(text.find("<sensor id=\"4\">"), text.find("<sensor id=\"1\">"));

  const Scenario a = parseScenarioXml(paper, "paper.xml");
  const Scenario b = parseScenarioXml(text, "paper.xml");
  expectVecNear(b.environment.earth_field, a.environment.earth_field, 0, "Earth field");
  for (int i = 0; i < 4; ++i) {
    expectVecNear(b.sensors[i].position, a.sensors[i].position, 0, "position");
    expectVecNear(b.sensors[i].errors.misalignment, a.sensors[i].errors.misalignment, 0, "αβγ");
  }
}

// --- (4) units -----------------------------------------------------------------------------

// Rewrites every value given in `from` into `to` (numbers × factor), e.g. all deg into rad.
std::string convertUnits(const std::string& text, const std::string& from, const std::string& to,
                         double factor, int* converted) {
  const std::regex element("unit=\"" + from + "\">([^<]*)<");
  std::string out;
  auto it = std::sregex_iterator(text.begin(), text.end(), element);
  std::size_t last = 0;
  *converted = 0;
  for (; it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out += text.substr(last, m.position(0) - last);
    std::istringstream in(m[1].str());
    std::ostringstream values;
    values.precision(17);
    for (double v; in >> v;) values << v * factor << ' ';
    out += "unit=\"" + to + "\">" + values.str() + "<";
    last = m.position(0) + m.length(0);
    ++*converted;
  }
  return out + text.substr(last);
}

void expectSameScenario(const Scenario& a, const Scenario& b) {
  const double tol = 1e-12;
  for (int i = 0; i < 4; ++i) {
    const std::string who = "sensor " + std::to_string(i + 1);
    expectVecNear(a.sensors[i].position, b.sensors[i].position, tol, who + " position");
    expectVecNear(a.sensors[i].installation_error, b.sensors[i].installation_error, tol, who + " d");
    expectVecNear(a.sensors[i].errors.nonorthogonality, b.sensors[i].errors.nonorthogonality, tol, who);
    expectVecNear(a.sensors[i].errors.misalignment, b.sensors[i].errors.misalignment, tol, who);
    expectVecNear(a.sensors[i].errors.scale, b.sensors[i].errors.scale, tol, who);
    expectVecNear(a.sensors[i].errors.offset, b.sensors[i].errors.offset, tol, who);
  }
  EXPECT_NEAR(a.error_ranges.nonorthogonality, b.error_ranges.nonorthogonality, tol);
  EXPECT_NEAR(a.error_ranges.misalignment, b.error_ranges.misalignment, tol);
  EXPECT_NEAR(a.error_ranges.installation, b.error_ranges.installation, tol);
  ASSERT_EQ(a.environment.dipoles.size(), b.environment.dipoles.size());
  for (std::size_t k = 0; k < a.environment.dipoles.size(); ++k)
    expectVecNear(a.environment.dipoles[k].position, b.environment.dipoles[k].position, tol,
                  "dipole");
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t k = 0; k < a.segments.size(); ++k) {
    SCOPED_TRACE(a.segments[k].name);
    ASSERT_EQ(a.segments[k].path.index(), b.segments[k].path.index());
    if (const auto* p = std::get_if<StraightPass>(&a.segments[k].path)) {
      const auto& q = std::get<StraightPass>(b.segments[k].path);
      expectVecNear(p->start, q.start, 1e-9, "start");
      expectVecNear(p->end, q.end, 1e-9, "end");
      EXPECT_LT(p->attitude.angularDistance(q.attitude), tol);
    } else if (const auto* m = std::get_if<UniformFieldManoeuvre>(&a.segments[k].path)) {
      const auto& n = std::get<UniformFieldManoeuvre>(b.segments[k].path);
      expectVecNear(m->centre, n.centre, 1e-9, "centre");
      EXPECT_NEAR(m->heading_max, n.heading_max, tol);
      EXPECT_NEAR(m->pitch_min, n.pitch_min, tol);
      EXPECT_NEAR(m->roll_max, n.roll_max, tol);
    } else {
      const auto& w = std::get<WaypointPath>(a.segments[k].path).waypoints;
      const auto& v = std::get<WaypointPath>(b.segments[k].path).waypoints;
      ASSERT_EQ(w.size(), v.size());
      for (std::size_t j = 0; j < w.size(); ++j) {
        expectVecNear(w[j].position, v[j].position, 1e-9, "waypoint");
        EXPECT_LT(w[j].attitude.angularDistance(v[j].attitude), tol);
      }
    }
  }
}

TEST(ScenarioUnits, MillimetresAndRadiansGiveTheSameScenarioAsMetresAndDegrees) {
  for (const char* file : {"paper.xml", "equilateral.xml"}) {
    SCOPED_TRACE(file);
    const std::string original = readText(kScenarioDir + file);
    int n_m = 0, n_mm = 0, n_deg = 0;
    // mm → m first (so the m → mm step below does not touch them), then m → mm, deg → rad.
    std::string text = convertUnits(original, "mm", "m_", 1e-3, &n_mm);
    text = convertUnits(text, "m", "mm", 1e3, &n_m);
    text = std::regex_replace(text, std::regex("unit=\"m_\""), "unit=\"m\"");
    text = convertUnits(text, "deg", "rad", kPi / 180.0, &n_deg);
    EXPECT_GT(n_m, 5);
    EXPECT_GT(n_mm, 1);
    EXPECT_GT(n_deg, 5);
    ASSERT_EQ(text.find("unit=\"deg\""), std::string::npos);
    const Scenario a = parseScenarioXml(original, file);
    const Scenario b = parseScenarioXml(text, std::string(file) + " (converted)");
    expectSameScenario(a, b);
  }
}

}  // namespace
}  // namespace magtensor
