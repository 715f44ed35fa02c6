#pragma once
// Everything the forward model needs, as plain data. Filled by the XML reader
// (scenario_xml.hpp); the file format is documented in deploy/scenarios/FORMAT.md.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "magtensor/core/dipole.hpp"
#include "magtensor/core/pose.hpp"
#include "magtensor/core/sensor_error.hpp"
#include "magtensor/core/types.hpp"

namespace magtensor {

// Tag carried by every sample (and on the raw-sample DDS topic).
enum class Phase : std::uint8_t {
  Unspecified = 0,
  CalibrationManoeuvre = 1,  // uniform-field manoeuvre (§6)
  TargetWindow = 2,          // target-pass samples used by constraint identification (§5)
  Survey = 3,                // everything else
};
const char* toString(Phase p);

struct SensorSpec {
  Vec3 position = Vec3::Zero();            // nominal body-frame position r_i (m)
  SensorErrors errors;                     // §3
  Vec3 installation_error = Vec3::Zero();  // d_i (m): the sensor really sits at r_i + d_i
};

// Ranges the errors are known to lie within (§8); identification bounds derive from them.
struct ErrorRanges {
  double nonorthogonality = 0.0;  // rad
  double scale = 0.0;
  double offset = 0.0;        // nT
  double misalignment = 0.0;  // rad
  double installation = 0.0;  // m
};

struct StraightPass {  // constant attitude, positions evenly spaced from start to end inclusive
  Vec3 start = Vec3::Zero();
  Vec3 end = Vec3::Zero();
  Quat attitude = Quat::Identity();
};
struct UniformFieldManoeuvre {  // random attitudes about a fixed point far from any target
  Vec3 centre = Vec3::Zero();
  double heading_min = 0.0, heading_max = 0.0;  // rad
  double pitch_min = 0.0, pitch_max = 0.0;      // rad
  double roll_min = 0.0, roll_max = 0.0;        // rad
};
struct Waypoint {
  Vec3 position = Vec3::Zero();
  Quat attitude = Quat::Identity();
};
struct WaypointPath {  // piecewise-linear positions, slerped attitudes, samples spread by arc length
  std::vector<Waypoint> waypoints;
};
// Continuous manoeuvre about a fixed point (METHOD §10): at t = k / sample rate
//   heading = heading_centre + heading_amplitude · sin(2π t / heading_period)
//   pitch = pitch_amplitude · sin(2π t / pitch_period),  roll = roll_amplitude · sin(2π t / roll_period)
// so the attitude has rates (peak heading rate 2π·amplitude/period), which the eddy terms need.
struct ContinuousManoeuvre {
  Vec3 centre = Vec3::Zero();
  double heading_centre = 0.0, heading_amplitude = 0.0, heading_period = 1.0;  // rad, rad, s
  double pitch_amplitude = 0.0, pitch_period = 1.0;                            // rad, s
  double roll_amplitude = 0.0, roll_period = 1.0;                              // rad, s
  Quat attitudeAt(double t) const;
};

struct Segment {
  std::string name;
  Phase phase = Phase::Survey;
  std::size_t samples = 0;
  std::variant<StraightPass, UniformFieldManoeuvre, WaypointPath, ContinuousManoeuvre> path;
};

// A run of samples inside one named segment.
struct SampleRange {
  std::string segment;
  std::size_t first = 0;
  std::size_t count = 0;
};

// Which samples identify and which are scored (§8: first 50 pass samples identify, 200 scored).
struct EvaluationPlan {
  std::optional<std::string> manoeuvre_segment;  // uniform-field samples, if any
  std::optional<SampleRange> target_window;      // constraint-identification samples
  SampleRange score;                             // compensated and scored samples
};

// The vehicle's own field (METHOD §10): body-fixed point dipoles whose moment is
//   m_s = permanent_s + induced_s · B_s + eddy_s · dB_s/dt
// with B_s the ambient (Earth + targets) field at the source in the body frame (nT) and
// dB_s/dt its rate of change in the body frame (nT/s).
struct VehicleSource {
  Vec3 position = Vec3::Zero();   // body frame (m)
  Vec3 permanent = Vec3::Zero();  // A·m², body frame
  Mat3 induced = Mat3::Zero();    // χ, A·m²/nT
  Mat3 eddy = Mat3::Zero();       // ε, A·m²·s/nT
  Vec3 moment(const Vec3& ambient_body, const Vec3& ambient_rate_body) const {
    return permanent + induced * ambient_body + eddy * ambient_rate_body;
  }
};
struct Vehicle {
  std::vector<VehicleSource> sources;
  // false (<vehicle response="uniform">, METHOD §10): for the field a source puts on sensor i,
  // B_s is the ambient field at sensor i (and its rate), as if the ambient field were uniform
  // across the vehicle — exactly what a per-sensor uniform-field calibration absorbs. Not
  // physics (the moment depends on the sensor it is seen from): an attribution experiment that
  // leaves the calibration manoeuvre as it is and removes only the response to the
  // non-uniform part of the targets' fields.
  bool responds_at_sources = true;
  // Field / gradient of all sources at a body-frame point (body frame), given each source's
  // ambient field and its rate (one entry per source).
  Vec3 field(const Vec3& body_point, const std::vector<Vec3>& ambient,
             const std::vector<Vec3>& ambient_rate) const;
  Mat3 gradient(const Vec3& body_point, const std::vector<Vec3>& ambient,
                const std::vector<Vec3>& ambient_rate) const;
};

struct Scenario {
  std::string name;
  std::string source;  // file it was read from, for messages
  std::uint32_t array_id = 1;
  std::array<SensorSpec, kSensorCount> sensors;
  ErrorRanges error_ranges;
  MagneticEnvironment environment;  // world frame
  double noise_nT = 0.0;            // white noise σ per axis
  std::uint64_t seed = 0;
  double sample_rate_hz = 0.0;
  std::vector<Segment> segments;
  EvaluationPlan evaluation;
  std::optional<Vehicle> vehicle;  // absent: the sensors sit on a non-magnetic platform

  SensorVectors nominalPositions() const;
  // Global sample index of (segment, index within segment); throws if out of range.
  std::size_t globalIndex(const std::string& segment, std::size_t index) const;
  std::size_t totalSamples() const;
  const Segment& segment(const std::string& name) const;  // throws naming the segment
};

}  // namespace magtensor
