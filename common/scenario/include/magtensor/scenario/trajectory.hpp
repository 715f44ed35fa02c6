#pragma once
// Expands trajectory segments into one pose per sample (deterministic for a given seed).
#include <vector>

#include "magtensor/scenario/scenario.hpp"

namespace magtensor {

struct Random;  // simulator.hpp

std::vector<Pose> segmentPoses(const Segment& segment, Random& rng);

}  // namespace magtensor
