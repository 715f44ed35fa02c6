#pragma once
// Limits a received calibration is checked against (core checkCalibration()), derived from the
// configured error ranges with the same E/F bounds the identification methods work within.
#include "magtensor/core/calibration_check.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/scenario/scenario.hpp"

namespace magtensor {

// Every bound is `margin` times the one the ranges imply (efBounds() for E and F; |K| entries
// for M − I; r_c (1 + 2 r_mis) for offsets), and never below a small absolute floor so that
// an error range of zero still admits the noise an identification fits. Ranges that leave every
// error at zero give the generous defaults of CalibrationLimits.
CalibrationLimits calibrationLimitsFor(const ErrorRanges& ranges, const Tetrahedron& geometry, double margin);

}  // namespace magtensor
