#pragma once
// Expands trajectory segments into one pose per sample (deterministic for a given seed).
#include <optional>
#include <vector>

#include "magtensor/scenario/scenario.hpp"

namespace magtensor {

struct Random;  // simulator.hpp

// Pose of every sample; sample k of the segment is at t = k / sample_rate_hz (the continuous
// manoeuvre needs the rate; the other kinds do not).
std::vector<Pose> segmentPoses(const Segment& segment, Random& rng, double sample_rate_hz);

// Pose at a fractional sample index u of the segment (for rates), or nothing for the random
// uniform-field manoeuvre, whose attitudes are held (no rate).
std::optional<Pose> poseAt(const Segment& segment, double u, double sample_rate_hz);

}  // namespace magtensor
