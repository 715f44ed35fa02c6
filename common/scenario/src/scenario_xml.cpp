// Scenario XML reader (format: deploy/scenarios/FORMAT.md). Strict by design: every physical
// quantity must be present with an explicit unit, unknown elements and attributes are refused
// (they are usually typos), and every error names file, line and element path.
#include "magtensor/scenario/scenario_xml.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "magtensor/core/geometry.hpp"

namespace magtensor {

ScenarioError::ScenarioError(const std::string& file, int line, const std::string& element,
                             const std::string& problem)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + element + ": " + problem),
      file_(file),
      line_(line),
      element_(element) {}

namespace {

using tinyxml2::XMLAttribute;
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// A unit family: accepted spellings and their factor to the code's unit (m, rad, nT, A·m², Hz).
struct UnitKind {
  const char* quantity;
  std::vector<std::pair<std::string, double>> units;  // empty: dimensionless, no unit attribute
};
const UnitKind kLength{"length", {{"m", 1.0}, {"mm", 1e-3}}};
const UnitKind kAngle{"angle", {{"deg", kDeg}, {"rad", 1.0}}};
const UnitKind kField{"magnetic field", {{"nT", 1.0}}};
const UnitKind kMoment{"magnetic moment", {{"A*m^2", 1.0}}};
const UnitKind kRate{"sample rate", {{"Hz", 1.0}}};
const UnitKind kNone{"dimensionless", {}};
const UnitKind kTime{"time", {{"s", 1.0}}};
const UnitKind kSusceptibility{"induced-moment coefficient", {{"A*m^2/nT", 1.0}}};
const UnitKind kEddyCoefficient{"eddy-moment coefficient", {{"A*m^2*s/nT", 1.0}}};

std::string joinUnits(const UnitKind& k) {
  std::string s;
  for (const auto& u : k.units) s += (s.empty() ? "" : ", ") + u.first;
  return s;
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// An element with the path used in messages ("scenario/array/sensor[2]/scale").
// Physical bounds of a scenario (issue 10): values beyond them are input errors, not physics.
constexpr double kMaxCoordinateM = 1.0e7;      // positions (beyond the Earth's radius)
constexpr double kMaxMomentAm2 = 1.0e10;       // dipole moment per axis (a ship is ~1e6)
constexpr double kMaxFieldNT = 1.0e6;          // Earth field per axis (Earth: < 7e4 nT)
constexpr double kMaxNoiseNT = 1.0e4;          // noise sigma
constexpr std::size_t kMaxSamples = 10000000;  // per scenario (memory: ~1 kB per sample)
constexpr double kMinDipoleClearanceM = 1.0;   // path to dipole, beyond the array's extent

struct Node {
  const XMLElement* e;
  std::string path;
};

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  Scenario read(const std::string& text);

 private:
  [[noreturn]] void fail(int line, const std::string& path, const std::string& problem) const {
    throw ScenarioError(file_, line, path, problem);
  }
  [[noreturn]] void fail(const Node& n, const std::string& problem) const {
    fail(n.e->GetLineNum(), n.path, problem);
  }

  // --- structure ---------------------------------------------------------------------------
  // Refuses child elements not in `allowed`, repeats of single children, and stray text.
  // `repeatable` lists children that may occur more than once.
  void checkChildren(const Node& n, const std::vector<std::string>& allowed,
                     const std::vector<std::string>& repeatable = {}) const {
    std::set<std::string> seen;
    for (const XMLNode* c = n.e->FirstChild(); c; c = c->NextSibling()) {
      if (const XMLElement* ce = c->ToElement()) {
        const std::string name = ce->Name();
        if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
          std::string list;
          for (const auto& a : allowed) list += (list.empty() ? "<" : ">, <") + a;
          fail(ce->GetLineNum(), n.path + "/" + name,
               "unknown element" +
                   (allowed.empty() ? std::string(" (<") + n.e->Name() + "> has no child elements)"
                                    : " (allowed in <" + std::string(n.e->Name()) + ">: " + list +
                                          ">)"));
        }
        const bool many =
            std::find(repeatable.begin(), repeatable.end(), name) != repeatable.end();
        if (!many && !seen.insert(name).second)
          fail(ce->GetLineNum(), n.path + "/" + name, "element given more than once");
      } else if (c->ToText()) {
        const std::string text = trimmed(c->Value());
        if (!text.empty()) fail(c->GetLineNum(), n.path, "unexpected text '" + text + "'");
      }
    }
  }
  void checkAttributes(const Node& n, const std::vector<std::string>& allowed) const {
    for (const XMLAttribute* a = n.e->FirstAttribute(); a; a = a->Next()) {
      if (std::find(allowed.begin(), allowed.end(), a->Name()) == allowed.end()) {
        std::string list;
        for (const auto& s : allowed) list += (list.empty() ? "" : ", ") + s;
        fail(a->GetLineNum(), n.path,
             "unknown attribute '" + std::string(a->Name()) + "'" +
                 (allowed.empty() ? " (this element takes no attributes)"
                                  : " (allowed: " + list + ")"));
      }
    }
  }
  Node child(const Node& parent, const char* name) const {
    const XMLElement* c = parent.e->FirstChildElement(name);
    if (!c)  // reported at the parent's line: that is where it should be
      fail(parent.e->GetLineNum(), parent.path + "/" + name,
           std::string("missing element <") + name + "> (required in <" + parent.e->Name() +
               ">)");
    return {c, parent.path + "/" + name};
  }
  std::string attribute(const Node& n, const char* name) const {
    const char* v = n.e->Attribute(name);
    if (!v) fail(n, std::string("missing attribute '") + name + "'");
    std::string s = trimmed(v);
    if (s.empty()) fail(n, std::string("attribute '") + name + "' is empty");
    return s;
  }

  // --- leaf values -------------------------------------------------------------------------
  static std::string trimmed(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
  }
  // All text of a leaf element (comments may split it); refuses child elements.
  std::string leafText(const Node& n) const {
    std::string text;
    for (const XMLNode* c = n.e->FirstChild(); c; c = c->NextSibling()) {
      if (const XMLElement* ce = c->ToElement())
        fail(ce->GetLineNum(), n.path + "/" + ce->Name(),
             std::string("unknown element (<") + n.e->Name() + "> holds a value, no elements)");
      if (c->ToText()) text += std::string(" ") + c->Value();
    }
    return text;
  }
  double number(const Node& n, const std::string& token) const {
    const char* b = token.data();
    const char* e = b + token.size();
    if (b != e && *b == '+' && e - b > 1 && b[1] != '-') ++b;  // from_chars takes no '+'
    double v = 0.0;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || b == e)
      fail(n, "'" + token + "' is not a number");
    if (!std::isfinite(v)) fail(n, "'" + token + "' is not a finite number");
    return v;
  }
  std::vector<double> numbers(const Node& n, std::size_t expected) const {
    std::istringstream in(leafText(n));
    std::vector<double> v;
    for (std::string tok; in >> tok;) v.push_back(number(n, tok));
    if (v.size() != expected)
      fail(n, "expected " + std::to_string(expected) + (expected == 1 ? " number" : " numbers") +
                  ", got " + std::to_string(v.size()));
    return v;
  }
  // Factor from the element's `unit` attribute to code units; `kNone` refuses any unit.
  double unitFactor(const Node& n, const UnitKind& kind) const {
    if (kind.units.empty()) return 1.0;
    const char* u = n.e->Attribute("unit");
    if (!u)
      fail(n, std::string("missing attribute 'unit' (") + kind.quantity +
                  "; accepted: " + joinUnits(kind) + ")");
    for (const auto& [name, factor] : kind.units)
      if (name == u) return factor;
    fail(n, "unknown unit '" + std::string(u) + "' for a " + kind.quantity +
                " (accepted: " + joinUnits(kind) + ")");
  }
  std::vector<double> quantity(const Node& n, const UnitKind& kind, std::size_t count,
                               const std::vector<std::string>& extra_attributes = {}) const {
    std::vector<std::string> attrs = extra_attributes;
    if (!kind.units.empty()) attrs.push_back("unit");
    checkAttributes(n, attrs);
    const double f = unitFactor(n, kind);
    auto v = numbers(n, count);
    for (double& x : v) x *= f;
    return v;
  }
  Vec3 vec3(const Node& parent, const char* name, const UnitKind& kind) const {
    const Node n = child(parent, name);
    const auto v = quantity(n, kind, 3);
    // Physical bounds (issue 10): nothing simulated may overflow to inf/NaN downstream.
    const double limit = &kind == &kLength ? kMaxCoordinateM : &kind == &kMoment ? kMaxMomentAm2 : 0.0;
    if (limit > 0)
      for (double x : v)
        if (!(std::abs(x) <= limit))
          fail(n, fmt(x) + " is beyond the physical bound ±" + fmt(limit) + (&kind == &kLength ? " m" : " A*m^2"));
    return {v[0], v[1], v[2]};
  }
  double scalar(const Node& parent, const char* name, const UnitKind& kind) const {
    return quantity(child(parent, name), kind, 1)[0];
  }
  std::uint64_t unsignedText(const Node& n, const std::string& text, const std::string& what,
                             std::uint64_t max = UINT64_MAX) const {
    const std::string t = trimmed(text);
    std::uint64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || v > max)
      fail(n, what + " '" + t + "' is not an unsigned integer" +
                  (max != UINT64_MAX ? " up to " + std::to_string(max) : ""));
    return v;
  }
  std::uint64_t unsignedAttribute(const Node& n, const char* name,
                                  std::uint64_t max = UINT64_MAX) const {
    return unsignedText(n, attribute(n, name), std::string("attribute '") + name + "'", max);
  }
  // heading pitch roll in an angle unit → body→world quaternion.
  Quat attitude(const Node& parent) const {
    const Node n = child(parent, "attitude");
    const auto a = quantity(n, kAngle, 3);
    checkPitch(n, a[1]);
    return attitudeFromEuler(a[0], a[1], a[2]);
  }
  void checkPitch(const Node& n, double pitch_rad) const {
    if (std::abs(pitch_rad) > kPi / 2 + 1e-12)
      fail(n, "pitch " + fmt(pitch_rad / kDeg) + " deg is outside [-90, 90] deg");
  }

  // --- sections ----------------------------------------------------------------------------
  void readArray(const Node& scenario, Scenario& s);
  void readErrorRanges(const Node& scenario, Scenario& s);
  void checkSensorsWithinRanges(const Scenario& s) const;
  void readEnvironment(const Node& scenario, Scenario& s);
  void readVehicle(const Node& scenario, Scenario& s);
  void readTrajectory(const Node& scenario, Scenario& s);
  void readEvaluation(const Node& scenario, Scenario& s);
  SampleRange readRange(const Node& n, const Scenario& s) const;
  const Segment& segmentNamed(const Node& n, const Scenario& s, const std::string& name) const;
  void checkClearance(const Node& n, const Scenario& s, const Segment& seg) const;

  std::string file_;
  std::array<Node, kSensorCount> sensor_nodes_{};
  std::map<std::string, Node> range_nodes_;
};

Scenario Reader::read(const std::string& text) {
  XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    const int line = std::max(1, doc.ErrorLineNum());
    // ErrorStr() reads "Error=NAME ErrorID=.. Line number=N: detail"; keep name and detail.
    std::string detail = doc.ErrorStr() ? doc.ErrorStr() : "";
    const auto colon = detail.find(": ", detail.find("Line number="));
    detail = colon == std::string::npos ? "" : ": " + detail.substr(colon + 2);
    fail(line, "document",
         doc.ErrorID() == tinyxml2::XML_ERROR_EMPTY_DOCUMENT
             ? std::string("empty document, expected a <scenario> element")
             : "not well-formed XML (" + std::string(doc.ErrorName()) + detail + ")");
  }
  const XMLElement* root = doc.RootElement();
  if (!root) fail(1, "document", "no root element, expected <scenario>");
  if (std::string(root->Name()) != "scenario")
    fail(root->GetLineNum(), root->Name(), "root element must be <scenario>");
  if (const XMLElement* extra = root->NextSiblingElement())
    fail(extra->GetLineNum(), extra->Name(), "second root element after <scenario>");

  const Node sc{root, "scenario"};
  checkAttributes(sc, {"name", "array_id"});
  checkChildren(sc, {"array", "error_ranges", "environment", "vehicle", "noise", "seed",
                     "sample_rate", "trajectory", "evaluation"});

  Scenario s;
  s.source = file_;
  s.name = attribute(sc, "name");
  s.array_id = static_cast<std::uint32_t>(unsignedAttribute(sc, "array_id", UINT32_MAX));

  readArray(sc, s);
  readErrorRanges(sc, s);
  checkSensorsWithinRanges(s);
  readEnvironment(sc, s);
  readVehicle(sc, s);

  const Node noise = child(sc, "noise");
  s.noise_nT = quantity(noise, kField, 1)[0];
  if (s.noise_nT < 0) fail(noise, "noise must not be negative, got " + fmt(s.noise_nT) + " nT");
  if (s.noise_nT > kMaxNoiseNT)
    fail(noise, "noise " + fmt(s.noise_nT) + " nT is beyond the physical bound " + fmt(kMaxNoiseNT) + " nT");

  const Node seed = child(sc, "seed");
  checkAttributes(seed, {});
  s.seed = unsignedText(seed, leafText(seed), "seed");

  const Node rate = child(sc, "sample_rate");
  s.sample_rate_hz = quantity(rate, kRate, 1)[0];
  if (!(s.sample_rate_hz > 0))
    fail(rate, "sample rate must be positive, got " + fmt(s.sample_rate_hz) + " Hz");

  readTrajectory(sc, s);
  readEvaluation(sc, s);
  return s;
}

void Reader::readArray(const Node& sc, Scenario& s) {
  const Node array = child(sc, "array");
  checkAttributes(array, {});
  checkChildren(array, {"sensor"}, {"sensor"});
  std::array<bool, kSensorCount> seen{};
  int ordinal = 0;
  for (const XMLElement* e = array.e->FirstChildElement("sensor"); e;
       e = e->NextSiblingElement("sensor")) {
    ++ordinal;
    const Node raw{e, array.path + "/sensor"};
    checkAttributes(raw, {"id"});
    const auto id = unsignedAttribute(raw, "id");
    if (id < 1 || id > kSensorCount)
      fail(raw, "sensor id " + std::to_string(id) + " out of range (1.." +
                    std::to_string(kSensorCount) + ")");
    const Node n{e, array.path + "/sensor[" + std::to_string(id) + "]"};
    if (seen[id - 1])
      fail(n, "duplicate sensor id " + std::to_string(id) + " (first given at line " +
                  std::to_string(sensor_nodes_[id - 1].e->GetLineNum()) + ")");
    seen[id - 1] = true;
    sensor_nodes_[id - 1] = n;

    checkChildren(n, {"position", "nonorthogonality", "scale", "offset", "misalignment",
                      "installation_error"});
    SensorSpec& spec = s.sensors[id - 1];
    spec.position = vec3(n, "position", kLength);
    spec.errors.nonorthogonality = vec3(n, "nonorthogonality", kAngle);
    spec.errors.scale = vec3(n, "scale", kNone);
    spec.errors.offset = vec3(n, "offset", kField);
    spec.errors.misalignment = vec3(n, "misalignment", kAngle);
    spec.installation_error = vec3(n, "installation_error", kLength);
  }
  for (int i = 0; i < kSensorCount; ++i)
    if (!seen[i])
      fail(array, "missing <sensor id=\"" + std::to_string(i + 1) + "\"> (sensors 1.." +
                      std::to_string(kSensorCount) + " are all required)");
  try {
    Tetrahedron geometry(s.nominalPositions());
  } catch (const GeometryError& err) {
    fail(array, std::string("sensor positions unusable: ") + err.what());
  }
}

void Reader::readErrorRanges(const Node& sc, Scenario& s) {
  const Node n = child(sc, "error_ranges");
  checkAttributes(n, {});
  checkChildren(n, {"nonorthogonality", "scale", "offset", "misalignment", "installation"});
  auto bound = [&](const char* name, const UnitKind& kind) {
    const Node c = child(n, name);
    range_nodes_[name] = c;
    const double v = quantity(c, kind, 1)[0];
    if (v < 0) fail(c, "an error bound must not be negative, got " + fmt(v));
    return v;
  };
  ErrorRanges& r = s.error_ranges;
  r.nonorthogonality = bound("nonorthogonality", kAngle);
  r.scale = bound("scale", kNone);
  r.offset = bound("offset", kField);
  r.misalignment = bound("misalignment", kAngle);
  r.installation = bound("installation", kLength);
}

// A sensor error outside the file's own declared bounds would make the identification bounds
// (derived from error_ranges) exclude the truth: the file contradicts itself.
void Reader::checkSensorsWithinRanges(const Scenario& s) const {
  struct Check {
    const char* element;
    const char* range;
    double bound;
    double display;  // code unit → unit shown in the message
    const char* unit;
  };
  const ErrorRanges& r = s.error_ranges;
  const Check checks[] = {
      {"nonorthogonality", "nonorthogonality", r.nonorthogonality, 1 / kDeg, "deg"},
      {"scale", "scale", r.scale, 1.0, ""},
      {"offset", "offset", r.offset, 1.0, " nT"},
      {"misalignment", "misalignment", r.misalignment, 1 / kDeg, "deg"},
      {"installation_error", "installation", r.installation, 1e3, " mm"},
  };
  for (int i = 0; i < kSensorCount; ++i) {
    const SensorSpec& spec = s.sensors[i];
    const Vec3 values[] = {spec.errors.nonorthogonality, spec.errors.scale, spec.errors.offset,
                           spec.errors.misalignment, spec.installation_error};
    for (int k = 0; k < 5; ++k) {
      const Check& c = checks[k];
      for (int j = 0; j < 3; ++j) {
        if (std::abs(values[k][j]) > c.bound * (1 + 1e-9)) {
          const Node& sn = sensor_nodes_[i];
          const XMLElement* e = sn.e->FirstChildElement(c.element);
          const std::string unit = std::string(c.unit) == "deg" ? " deg" : c.unit;
          fail(e->GetLineNum(), sn.path + "/" + c.element,
               "component " + std::to_string(j + 1) + " = " + fmt(values[k][j] * c.display) +
                   unit + " is outside the declared bound ±" + fmt(c.bound * c.display) + unit +
                   " (scenario/error_ranges/" + c.range + ", line " +
                   std::to_string(range_nodes_.at(c.range).e->GetLineNum()) + ")");
        }
      }
    }
  }
}

void Reader::readEnvironment(const Node& sc, Scenario& s) {
  const Node env = child(sc, "environment");
  checkAttributes(env, {});
  checkChildren(env, {"earth_field", "dipole"}, {"dipole"});
  const Node earth = child(env, "earth_field");
  const auto b = quantity(earth, kField, 3, {"frame"});
  const std::string frame = attribute(earth, "frame");
  if (frame != "NED") fail(earth, "unknown frame '" + frame + "' (accepted: NED)");
  s.environment.earth_field = Vec3(b[0], b[1], b[2]);
  for (double x : b)
    if (!(std::abs(x) <= kMaxFieldNT))
      fail(earth, "component " + fmt(x) + " nT is beyond the physical bound ±" + fmt(kMaxFieldNT) + " nT");
  int k = 0;
  for (const XMLElement* e = env.e->FirstChildElement("dipole"); e;
       e = e->NextSiblingElement("dipole")) {
    const Node n{e, env.path + "/dipole[" + std::to_string(++k) + "]"};
    checkAttributes(n, {});
    checkChildren(n, {"position", "moment"});
    Dipole d;
    d.position = vec3(n, "position", kLength);
    d.moment = vec3(n, "moment", kMoment);
    s.environment.dipoles.push_back(d);
  }
}

// §10: body-fixed sources; each must sit off the array (a point dipole's field diverges at it).
void Reader::readVehicle(const Node& sc, Scenario& s) {
  const XMLElement* ve = sc.e->FirstChildElement("vehicle");
  if (!ve) return;
  const Node v{ve, sc.path + "/vehicle"};
  checkAttributes(v, {"response"});
  checkChildren(v, {"source"}, {"source"});
  Vehicle vehicle;
  if (ve->Attribute("response")) {
    const std::string response = attribute(v, "response");
    if (response == "uniform") vehicle.responds_at_sources = false;
    else if (response != "ambient")
      fail(v, "unknown response '" + response + "' (accepted: ambient, uniform)");
  }
  int k = 0;
  for (const XMLElement* e = ve->FirstChildElement("source"); e; e = e->NextSiblingElement("source")) {
    const Node n{e, v.path + "/source[" + std::to_string(++k) + "]"};
    checkAttributes(n, {});
    checkChildren(n, {"position", "permanent", "induced", "eddy"});
    VehicleSource src;
    src.position = vec3(n, "position", kLength);
    src.permanent = vec3(n, "permanent", kMoment);
    auto matrix = [&](const char* name, const UnitKind& kind) {
      const auto m = quantity(child(n, name), kind, 9);
      Mat3 r;
      for (int j = 0; j < 9; ++j) r(j / 3, j % 3) = m[static_cast<std::size_t>(j)];
      return r;
    };
    src.induced = matrix("induced", kSusceptibility);
    src.eddy = matrix("eddy", kEddyCoefficient);
    for (int i = 0; i < kSensorCount; ++i) {
      const double d = (s.sensors[i].position - src.position).norm();
      if (d < 0.1)
        fail(child(n, "position"), "source is " + fmt(d) + " m from sensor " + std::to_string(i + 1) +
                                       " (a point source must be at least 0.1 m off the array)");
    }
    vehicle.sources.push_back(src);
  }
  if (vehicle.sources.empty()) fail(v, "at least 1 <source> element required, got 0");
  s.vehicle = std::move(vehicle);
}

void Reader::readTrajectory(const Node& sc, Scenario& s) {
  const Node traj = child(sc, "trajectory");
  checkAttributes(traj, {});
  const std::vector<std::string> kinds = {"straight_pass", "uniform_field_manoeuvre",
                                          "waypoints", "continuous_manoeuvre"};
  checkChildren(traj, kinds, kinds);
  std::map<std::string, int> name_lines;
  for (const XMLElement* e = traj.e->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string kind = e->Name();
    const Node raw{e, traj.path + "/" + kind};
    checkAttributes(raw, {"name", "samples", "phase"});
    Segment seg;
    seg.name = attribute(raw, "name");
    const Node n{e, raw.path + "[" + seg.name + "]"};
    if (!name_lines.emplace(seg.name, e->GetLineNum()).second)
      fail(n, "duplicate segment name '" + seg.name + "' (first used at line " +
                  std::to_string(name_lines[seg.name]) + ")");
    seg.samples = unsignedAttribute(n, "samples");
    const std::string phase = attribute(n, "phase");
    if (phase == "calibration_manoeuvre") seg.phase = Phase::CalibrationManoeuvre;
    else if (phase == "target_window") seg.phase = Phase::TargetWindow;
    else if (phase == "survey") seg.phase = Phase::Survey;
    else
      fail(n, "unknown phase '" + phase +
                  "' (accepted: calibration_manoeuvre, target_window, survey)");

    const std::size_t min_samples = kind == "uniform_field_manoeuvre" ? 1 : 2;  // continuous: 2
    if (seg.samples < min_samples)
      fail(n, "samples must be at least " + std::to_string(min_samples) + ", got " +
                  std::to_string(seg.samples));

    if (kind == "straight_pass") {
      checkChildren(n, {"start", "end", "attitude"});
      StraightPass p;
      p.start = vec3(n, "start", kLength);
      p.end = vec3(n, "end", kLength);
      p.attitude = attitude(n);
      seg.path = p;
    } else if (kind == "uniform_field_manoeuvre") {
      checkChildren(n, {"centre", "heading_range", "pitch_range", "roll_range"});
      UniformFieldManoeuvre m;
      m.centre = vec3(n, "centre", kLength);
      auto range = [&](const char* name, double& lo, double& hi, double limit_deg) {
        const Node r = child(n, name);
        const auto v = quantity(r, kAngle, 2);
        lo = v[0];
        hi = v[1];
        if (lo > hi)
          fail(r, "min " + fmt(lo / kDeg) + " deg is above max " + fmt(hi / kDeg) + " deg");
        if (limit_deg > 0 && (lo < -limit_deg * kDeg - 1e-12 || hi > limit_deg * kDeg + 1e-12))
          fail(r, "range [" + fmt(lo / kDeg) + ", " + fmt(hi / kDeg) +
                      "] deg is outside [-" + fmt(limit_deg) + ", " + fmt(limit_deg) + "] deg");
      };
      range("heading_range", m.heading_min, m.heading_max, 0.0);
      range("pitch_range", m.pitch_min, m.pitch_max, 90.0);
      range("roll_range", m.roll_min, m.roll_max, 180.0);
      seg.path = m;
    } else if (kind == "continuous_manoeuvre") {
      checkChildren(n, {"centre", "heading", "heading_period", "pitch_amplitude", "pitch_period",
                        "roll_amplitude", "roll_period"});
      ContinuousManoeuvre m;
      m.centre = vec3(n, "centre", kLength);
      const Node h = child(n, "heading");
      const auto hv = quantity(h, kAngle, 2);
      m.heading_centre = hv[0];
      m.heading_amplitude = hv[1];
      if (m.heading_amplitude < 0) fail(h, "amplitude must not be negative, got " + fmt(hv[1] / kDeg) + " deg");
      auto amplitude = [&](const char* name, double limit_deg) {
        const Node a = child(n, name);
        const double v = quantity(a, kAngle, 1)[0];
        if (v < 0 || v > limit_deg * kDeg + 1e-12)
          fail(a, "amplitude " + fmt(v / kDeg) + " deg is outside [0, " + fmt(limit_deg) + "] deg");
        return v;
      };
      auto period = [&](const char* name) {
        const Node p = child(n, name);
        const double v = quantity(p, kTime, 1)[0];
        if (!(v > 0)) fail(p, "period must be positive, got " + fmt(v) + " s");
        return v;
      };
      m.heading_period = period("heading_period");
      m.pitch_amplitude = amplitude("pitch_amplitude", 90.0);
      m.pitch_period = period("pitch_period");
      m.roll_amplitude = amplitude("roll_amplitude", 180.0);
      m.roll_period = period("roll_period");
      seg.path = m;
    } else {
      checkChildren(n, {"waypoint"}, {"waypoint"});
      WaypointPath w;
      int k = 0;
      for (const XMLElement* we = e->FirstChildElement("waypoint"); we;
           we = we->NextSiblingElement("waypoint")) {
        const Node wn{we, n.path + "/waypoint[" + std::to_string(++k) + "]"};
        checkAttributes(wn, {});
        checkChildren(wn, {"position", "attitude"});
        Waypoint p;
        p.position = vec3(wn, "position", kLength);
        p.attitude = attitude(wn);
        if (!w.waypoints.empty() && p.position == w.waypoints.back().position)
          fail(wn, "same position as waypoint[" + std::to_string(k - 1) +
                       "] (samples are spread by arc length; consecutive waypoints must differ)");
        w.waypoints.push_back(p);
      }
      if (w.waypoints.size() < 2)
        fail(n, "at least 2 <waypoint> elements required, got " +
                    std::to_string(w.waypoints.size()));
      seg.path = w;
    }
    if (seg.samples > kMaxSamples)
      fail(n, std::to_string(seg.samples) + " samples exceed the bound " + std::to_string(kMaxSamples));
    checkClearance(n, s, seg);
    s.segments.push_back(std::move(seg));
  }
  std::size_t total = 0;
  for (const auto& g : s.segments) total += g.samples;
  if (total > kMaxSamples)
    fail(traj, std::to_string(total) + " samples in all exceed the bound " + std::to_string(kMaxSamples));
  if (s.segments.empty())
    fail(traj, "no segments (expected <straight_pass>, <uniform_field_manoeuvre>, "
               "<continuous_manoeuvre> or <waypoints>)");
}

// Every point of a segment's path keeps 1 m plus the array's extent from every dipole: closer,
// the sensors would sit inside the source (the point-dipole model of §9 and the magnetometers'
// range both fail). Checked on the straight pieces of the path exactly, not on samples.
void Reader::checkClearance(const Node& n, const Scenario& s, const Segment& seg) const {
  double extent = 0;
  for (const auto& sensor : s.sensors) extent = std::max(extent, sensor.position.norm());
  const double min_distance = extent + kMinDipoleClearanceM;
  std::vector<std::pair<Vec3, Vec3>> pieces;
  if (const auto* p = std::get_if<StraightPass>(&seg.path)) pieces.emplace_back(p->start, p->end);
  else if (const auto* m = std::get_if<UniformFieldManoeuvre>(&seg.path)) pieces.emplace_back(m->centre, m->centre);
  else if (const auto* w = std::get_if<WaypointPath>(&seg.path))
    for (std::size_t i = 0; i + 1 < w->waypoints.size(); ++i)
      pieces.emplace_back(w->waypoints[i].position, w->waypoints[i + 1].position);
  for (std::size_t k = 0; k < s.environment.dipoles.size(); ++k) {
    const Vec3& d = s.environment.dipoles[k].position;
    for (const auto& [a, b] : pieces) {
      const Vec3 ab = b - a;
      const double t = ab.squaredNorm() > 0 ? std::clamp((d - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const double dist = (a + t * ab - d).norm();
      if (!(dist >= min_distance))
        fail(n, "path comes within " + fmt(dist) + " m of dipole[" + std::to_string(k + 1) + "] (minimum " +
                    fmt(min_distance) + " m: 1 m beyond the array's extent)");
    }
  }
}

const Segment& Reader::segmentNamed(const Node& n, const Scenario& s,
                                    const std::string& name) const {
  for (const auto& seg : s.segments)
    if (seg.name == name) return seg;
  std::string list;
  for (const auto& seg : s.segments) list += (list.empty() ? "'" : "', '") + seg.name;
  fail(n, "unknown segment '" + name + "' (segments: " + list + "')");
}

SampleRange Reader::readRange(const Node& n, const Scenario& s) const {
  checkAttributes(n, {"segment", "first", "count"});
  checkChildren(n, {});
  SampleRange r;
  r.segment = attribute(n, "segment");
  const Segment& seg = segmentNamed(n, s, r.segment);
  r.first = unsignedAttribute(n, "first");
  r.count = unsignedAttribute(n, "count");
  if (r.count == 0) fail(n, "count must be at least 1");
  if (r.first >= seg.samples || r.count > seg.samples - r.first)
    fail(n, "samples [" + std::to_string(r.first) + ", " + std::to_string(r.first + r.count) +
                ") run past the end of segment '" + seg.name + "' (" +
                std::to_string(seg.samples) + " samples)");
  return r;
}

void Reader::readEvaluation(const Node& sc, Scenario& s) {
  const Node ev = child(sc, "evaluation");
  checkAttributes(ev, {});
  checkChildren(ev, {"manoeuvre", "target_window", "score"});
  if (const XMLElement* e = ev.e->FirstChildElement("manoeuvre")) {
    const Node n{e, ev.path + "/manoeuvre"};
    checkAttributes(n, {"segment"});
    checkChildren(n, {});
    const std::string name = attribute(n, "segment");
    const Segment& seg = segmentNamed(n, s, name);
    if (seg.phase != Phase::CalibrationManoeuvre)
      fail(n, "segment '" + name + "' has phase " + toString(seg.phase) +
                  ", expected calibration_manoeuvre");
    s.evaluation.manoeuvre_segment = name;
  }
  if (const XMLElement* e = ev.e->FirstChildElement("target_window"))
    s.evaluation.target_window = readRange({e, ev.path + "/target_window"}, s);
  s.evaluation.score = readRange(child(ev, "score"), s);
}

}  // namespace

Scenario parseScenarioXml(const std::string& xml_text, const std::string& source_name) {
  return Reader(source_name).read(xml_text);
}

Scenario loadScenarioFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, 0, "document", std::string("cannot open file (") +
                                                        std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, "document", "read error");
  return parseScenarioXml(text.str(), path);
}

}  // namespace magtensor
