#include "magtensor/scenario/scenario.hpp"

#include <cmath>

#include <stdexcept>

namespace magtensor {

const char* toString(Phase p) {
  switch (p) {
    case Phase::CalibrationManoeuvre: return "calibration_manoeuvre";
    case Phase::TargetWindow: return "target_window";
    case Phase::Survey: return "survey";
    case Phase::Unspecified: break;
  }
  return "unspecified";
}

SensorVectors Scenario::nominalPositions() const {
  SensorVectors r;
  for (int i = 0; i < kSensorCount; ++i) r[i] = sensors[i].position;
  return r;
}

const Segment& Scenario::segment(const std::string& segment_name) const {
  for (const auto& s : segments)
    if (s.name == segment_name) return s;
  throw std::out_of_range("scenario '" + name + "': no segment named '" + segment_name + "'");
}

std::size_t Scenario::globalIndex(const std::string& segment_name, std::size_t index) const {
  std::size_t offset = 0;
  for (const auto& s : segments) {
    if (s.name == segment_name) {
      if (index >= s.samples)
        throw std::out_of_range("scenario '" + name + "': segment '" + segment_name + "' has " +
                                std::to_string(s.samples) + " samples, index " +
                                std::to_string(index) + " is past its end");
      return offset + index;
    }
    offset += s.samples;
  }
  throw std::out_of_range("scenario '" + name + "': no segment named '" + segment_name + "'");
}

Quat ContinuousManoeuvre::attitudeAt(double t) const {
  constexpr double kTwoPi = 6.283185307179586;
  return attitudeFromEuler(heading_centre + heading_amplitude * std::sin(kTwoPi * t / heading_period),
                           pitch_amplitude * std::sin(kTwoPi * t / pitch_period),
                           roll_amplitude * std::sin(kTwoPi * t / roll_period));
}

Vec3 Vehicle::field(const Vec3& x, const std::vector<Vec3>& ambient,
                    const std::vector<Vec3>& rate) const {
  Vec3 b = Vec3::Zero();
  for (std::size_t k = 0; k < sources.size(); ++k)
    b += dipoleField(Dipole{sources[k].position, sources[k].moment(ambient[k], rate[k])}, x);
  return b;
}

Mat3 Vehicle::gradient(const Vec3& x, const std::vector<Vec3>& ambient,
                       const std::vector<Vec3>& rate) const {
  Mat3 g = Mat3::Zero();
  for (std::size_t k = 0; k < sources.size(); ++k)
    g += dipoleGradient(Dipole{sources[k].position, sources[k].moment(ambient[k], rate[k])}, x);
  return g;
}

std::size_t Scenario::totalSamples() const {
  std::size_t n = 0;
  for (const auto& s : segments) n += s.samples;
  return n;
}

}  // namespace magtensor
