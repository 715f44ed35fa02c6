#include "recording.hpp"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <stdexcept>

#include "magtensor/dds/safe_file.hpp"
#include "topic_json.hpp"

namespace magtensor::tools {
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr int kFormatVersion = 1;
}

RecordingWriter::RecordingWriter(const std::string& directory, const std::vector<std::string>& roles,
                                 const std::map<std::string, std::string>& topic_names) {
  dds::prepareOutputDirectory(directory);  // created, or ours and not a symlink
  for (const auto& role : roles) {
    const auto& info = topicInfo(role);
    auto f = std::make_unique<File>();
    f->path = (fs::path(directory) / (role + ".jsonl")).string();
    f->out.open(f->path);  // no symlink followed, only our own file replaced (safe_file.hpp)
    json header = {{"magtensor_recording", kFormatVersion},
                   {"role", role},
                   {"topic", topic_names.count(role) ? topic_names.at(role) : "magtensor/" + role},
                   {"type", info.type_name},
                   {"units", info.units},
                   {"t_ns", "receive time, ns since the Unix epoch (recorder's wall clock)"}};
    f->out << header.dump() << "\n";
    files_[role] = std::move(f);
  }
}

void RecordingWriter::append(const std::string& role, std::int64_t t_ns, const json& sample) {
  auto& f = *files_.at(role);
  f.out << json{{"t_ns", t_ns}, {"sample", sample}}.dump() << "\n";
  ++f.count;
}

void RecordingWriter::flush() {
  for (auto& [role, f] : files_) {
    f->out.flush();
    if (!f->out) throw std::runtime_error("cannot write '" + f->path + "'");
  }
}

std::uint64_t RecordingWriter::count(const std::string& role) const { return files_.at(role)->count; }

RecordingContents readRecording(const std::string& directory, const std::vector<std::string>& roles_in,
                                const std::function<void(const std::string&, const json&)>& check) {
  if (!fs::is_directory(directory)) throw std::runtime_error("recording '" + directory + "' is not a directory");
  std::vector<std::string> roles = roles_in;
  if (roles.empty()) {
    for (const auto& i : topicInfos())
      if (fs::exists(fs::path(directory) / (i.role + ".jsonl"))) roles.push_back(i.role);
    if (roles.empty()) throw std::runtime_error("recording '" + directory + "' holds no ROLE.jsonl file");
  }
  RecordingContents out;
  for (const auto& role : roles) {
    topicInfo(role);  // throws naming the known roles
    const auto path = (fs::path(directory) / (role + ".jsonl")).string();
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read '" + path + "'");
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty file, expected a header line");
    json header;
    try {
      header = json::parse(line);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ":1: header is not JSON: " + e.what());
    }
    if (!header.is_object() || header.value("magtensor_recording", 0) != kFormatVersion ||
        header.value("role", "") != role || header.value("type", "") != topicInfo(role).type_name)
      throw std::runtime_error(path + ":1: not a magtensor recording header for role '" + role + "' (type " +
                               topicInfo(role).type_name + ", format " + std::to_string(kFormatVersion) + ")");
    out.topic_names[role] = header.value("topic", "magtensor/" + role);
    for (std::size_t n = 2; std::getline(in, line); ++n) {
      if (line.empty()) continue;
      try {
        json j = json::parse(line);
        if (!j.is_object() || !j.contains("t_ns") || !j["t_ns"].is_number_integer() || !j.contains("sample"))
          throw std::invalid_argument("expected {\"t_ns\": integer, \"sample\": {...}}");
        if (check) check(role, j["sample"]);
        out.samples.push_back({j["t_ns"].get<std::int64_t>(), role, std::move(j["sample"])});
      } catch (const std::exception& e) {
        out.errors.push_back(path + ":" + std::to_string(n) + ": " + e.what());
      }
    }
  }
  std::stable_sort(out.samples.begin(), out.samples.end(),
                   [](const RecordedSample& a, const RecordedSample& b) { return a.t_ns < b.t_ns; });
  return out;
}

}  // namespace magtensor::tools
