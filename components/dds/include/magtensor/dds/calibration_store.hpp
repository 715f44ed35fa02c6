#pragma once
// The calibration in use, kept on disk so a restarted process resumes with it (issue 10).
// File: a text header "magtensor-calibration 1 <payload bytes> <FNV-1a 64 hex>\n" then the
// calibration message in CDR (the topic's own serialisation, so nothing is re-encoded by hand).
// Written atomically: a fresh temp file in the same directory (O_EXCL, never a symlink),
// fsync, rename over the old file, fsync of the directory. A torn, truncated or corrupt file
// fails the checksum and is refused with a message; what loads is checked again by the caller
// (checkCalibrationMessage) before anything applies it.
#include <optional>
#include <string>
#include <variant>

#include "calibration.h"

namespace magtensor::dds {

// Throws std::runtime_error naming the file and the failing step.
void saveCalibrationFile(const std::string& path, const msg::Calibration& calibration);
// The calibration, or a message saying why the file is refused (missing file: nullopt).
std::optional<std::variant<msg::Calibration, std::string>> loadCalibrationFile(const std::string& path);

constexpr std::size_t kMaxCalibrationFileBytes = 1 << 20;  // far above one calibration (~2 kB)

}  // namespace magtensor::dds
