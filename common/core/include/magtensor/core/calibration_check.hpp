#pragma once
// Checks a calibration before anything applies, stores or records it. Pure: no DDS, no I/O.
// One function, one rule per parameter group, so new calibration terms add one rule each.
#include <cstdint>
#include <optional>
#include <string>

#include "magtensor/core/calibration.hpp"

namespace magtensor {

// Bounds a usable calibration must stay within. The defaults are generous physical limits;
// components derive tighter ones from the configured error ranges (calibrationLimitsFor()
// in the identification library) and widen them by a margin.
struct CalibrationLimits {
  double e_max = 10.0;           // |E(j,c)|, 1/m
  double f_max = 1.0e6;          // |F(j,k)|, nT/m
  double m_deviation_max = 0.5;  // |M(r,c) − I(r,c)| of a sensor correction
  double offset_max = 1.0e5;     // |offset| per axis, nT
  double condition_max = 100.0;  // 2-norm condition number of each sensor M
  double residual_max = 1.0e9;   // residual_rms (nT/m or nT)
  // §10 eddy terms (sensor-level calibrations only). |eddy(r,c)|: the eddy field of a 1 rad/s
  // turn (|dB/dt| ≤ |B|·1 rad/s) may be at most the share of the field M may correct, so the
  // default is m_deviation_max × 1 s; the sample period they were identified at must be a
  // plausible sampling interval (10 kHz .. 0.1 Hz).
  double eddy_max_s = 0.5;
  double eddy_period_min_s = 1.0e-4;
  double eddy_period_max_s = 10.0;
  // The eddy filter solves (I + (w0/Δt)·eddy[0]) c = ... each sample: its condition number is
  // how much it amplifies a reading's noise (not a sensor error, so not derived from the ranges).
  double eddy_filter_condition_max = 100.0;
  std::size_t name_max = 64;     // method and identifier names: 1..name_max printable chars
  // Versions are time-based (calibrationVersion()): one whose time lies further than this
  // in the future of the checking clock is refused, so an injected 2^64−1 cannot lock out
  // every later calibration.
  std::int64_t version_future_ms = 60000;
};

// The raw kind value of a message (an IDL enum may carry any number): known or not.
bool calibrationKindKnown(std::int64_t raw_kind);

struct CalibrationProblem {
  std::string reason;  // counter code: calibration_not_finite, calibration_out_of_bounds, ...
  std::string message; // names the parameter and its value
};

// nullopt when `c` may be used; otherwise the first problem found. `identifier` is the name of
// the producing identifier (from the message); `now_ms` is the checker's wall clock (Unix ms).
std::optional<CalibrationProblem> checkCalibration(const Calibration& c, const std::string& identifier,
                                                   const CalibrationLimits& limits, std::int64_t now_ms);

// Version scheme: (Unix ms << 20) | counter. Numbers grow with time, a restarted identifier
// starts above every number its predecessor used (its clock moved on), and a counter cannot
// wrap within one millisecond's 2^20 values.
constexpr int kVersionCounterBits = 20;
std::uint64_t calibrationVersion(std::int64_t unix_ms, std::uint32_t counter);
std::int64_t calibrationVersionTimeMs(std::uint64_t version);
// The version an identifier gives its next calibration: above `last` (its own or the highest
// plausible one seen) and at least the current time's first number.
std::uint64_t nextCalibrationVersion(std::uint64_t last, std::int64_t now_ms);

}  // namespace magtensor
