#pragma once
// A recording of chosen topics (components/tools/RECORDING.md): a directory with one JSON-lines
// file per topic, ROLE.jsonl. Line 1 is a header naming the topic, type and units; every other
// line is one sample as received: {"t_ns": receive time (ns, recorder's wall clock), "sample": {...}}.
// DDS-free, so the format is tested without middleware.
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "magtensor/dds/safe_file.hpp"

namespace magtensor::tools {

class RecordingWriter {
 public:
  // Creates `directory` if needed (refused if a symlink or another user's) and one file per
  // role (the overwrite rule of safe_file.hpp: only our own regular files are replaced).
  RecordingWriter(const std::string& directory, const std::vector<std::string>& roles,
                  const std::map<std::string, std::string>& topic_names);
  void append(const std::string& role, std::int64_t t_ns, const nlohmann::json& sample);
  void flush();
  std::uint64_t count(const std::string& role) const;

 private:
  struct File {
    dds::OutputFile out;
    std::string path;
    std::uint64_t count = 0;
  };
  std::map<std::string, std::unique_ptr<File>> files_;
};

struct RecordedSample {
  std::int64_t t_ns;
  std::string role;
  nlohmann::json sample;
};

struct RecordingContents {
  std::vector<RecordedSample> samples;   // every good line, ordered by t_ns (stable per file)
  std::map<std::string, std::string> topic_names;  // role -> topic name in the header
  std::vector<std::string> errors;       // "FILE:LINE: problem", one per bad line
};

// Reads ROLE.jsonl of each role (all roles present in the directory when `roles` is empty).
// A missing or unreadable directory/file, or a bad header, throws std::runtime_error naming
// it; a bad sample line is listed in `errors` and skipped, keeping the lines around it.
// `check` (may be empty) validates a sample against its type; it throws with the problem.
RecordingContents readRecording(
    const std::string& directory, const std::vector<std::string>& roles,
    const std::function<void(const std::string& role, const nlohmann::json& sample)>& check);

}  // namespace magtensor::tools
