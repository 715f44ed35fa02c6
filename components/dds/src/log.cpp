#include "magtensor/dds/log.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <stdexcept>

namespace magtensor::dds {
namespace {
std::mutex g_mutex;
std::string g_component = "magtensor";
std::atomic<int> g_level{static_cast<int>(LogLevel::Info)};

const char* levelName(LogLevel l) {
  switch (l) {
    case LogLevel::Debug: return "debug";
    case LogLevel::Info: return "info";
    case LogLevel::Warn: return "warn";
    case LogLevel::Error: return "error";
  }
  return "info";
}

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}
}  // namespace

void setLogComponent(const std::string& name) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_component = name;
}
void setLogLevel(LogLevel minimum) { g_level = static_cast<int>(minimum); }

LogLevel parseLogLevel(const std::string& text) {
  if (text == "debug") return LogLevel::Debug;
  if (text == "info") return LogLevel::Info;
  if (text == "warn") return LogLevel::Warn;
  if (text == "error") return LogLevel::Error;
  throw std::invalid_argument("log level '" + text + "' is not one of debug, info, warn, error");
}

std::string logfmtValue(const std::string& value) {
  bool quote = value.empty();
  for (char c : value)
    if (c == ' ' || c == '"' || c == '=' || c == '\n' || c == '\t') quote = true;
  if (!quote) return value;
  std::string out = "\"";
  for (char c : value) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    out += c;
  }
  return out + "\"";
}

LogLine::LogLine(LogLevel level, const std::string& event)
    : enabled_(static_cast<int>(level) >= g_level.load()) {
  if (!enabled_) return;
  std::string component;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    component = g_component;
  }
  text_ = "ts=" + utcNow() + " level=" + levelName(level) + " component=" + logfmtValue(component) +
          " event=" + logfmtValue(event);
}

LogLine& LogLine::field(const std::string& key, const std::string& value) {
  if (enabled_) text_ += " " + key + "=" + logfmtValue(value);
  return *this;
}

LogLine::~LogLine() {
  if (!enabled_ || text_.empty()) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s\n", text_.c_str());
  std::fflush(stderr);
}

}  // namespace magtensor::dds
